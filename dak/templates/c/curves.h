#define ${M}_N_LINKS ${n_links}
#define ${M}_ORDER ${order}
#define ${M}_P_MIN_BAR ${p_min}
#define ${M}_P_MAX_BAR ${p_max}

/* coefficients b_Kj .. b_0j of each angle (highest power first, for Horner's scheme), deg and bar */
static const ${R}_REAL ${P}_coef_[${M}_N_LINKS][${M}_ORDER + 1] = {
    ${rows}};
static const ${R}_REAL ${P}_length_mm_[${M}_N_LINKS] = ${lengths};
static const ${R}_REAL ${P}_base_mm_[2] = ${base};
static const ${R}_REAL ${P}_deg_ = (${R}_REAL)0.017453292519943295; /* pi / 180 */

static inline int ${P}_status_(${R}_REAL pressure_bar)
{
    if (isnan(pressure_bar)) return -1;
    return (pressure_bar < (${R}_REAL)${M}_P_MIN_BAR || pressure_bar > (${R}_REAL)${M}_P_MAX_BAR) ? 1 : 0;
}

/* Eq. 4/5: absolute angles phi_1..phi_N (deg) */
static inline int ${P}_angles(${R}_REAL pressure_bar, ${R}_REAL phi_deg[${M}_N_LINKS])
{
    int status = ${P}_status_(pressure_bar);
    if (status < 0) return status;
    for (int j = 0; j < ${M}_N_LINKS; ++j) {
        ${R}_REAL phi = 0;
        for (int k = 0; k <= ${M}_ORDER; ++k) phi = phi * pressure_bar + ${P}_coef_[j][k];
        phi_deg[j] = phi;
    }
    return status;
}

/* Eq. 7: relative angles q_i = phi_i - phi_(i-1), phi_0 = 0 (deg) */
static inline int ${P}_relative_angles(${R}_REAL pressure_bar, ${R}_REAL q_deg[${M}_N_LINKS])
{
    ${R}_REAL phi[${M}_N_LINKS];
    int status = ${P}_angles(pressure_bar, phi);
    if (status < 0) return status;
    q_deg[0] = phi[0];
    for (int j = 1; j < ${M}_N_LINKS; ++j) q_deg[j] = phi[j] - phi[j - 1];
    return status;
}

/* Eq. 6: joints A_0..A_N (mm) */
static inline int ${P}_shape(${R}_REAL pressure_bar, ${R}_REAL x_mm[${M}_N_LINKS + 1], ${R}_REAL y_mm[${M}_N_LINKS + 1])
{
    ${R}_REAL phi[${M}_N_LINKS], sx = 0, sy = 0;
    int status = ${P}_angles(pressure_bar, phi);
    if (status < 0) return status;
    x_mm[0] = ${P}_base_mm_[0];
    y_mm[0] = ${P}_base_mm_[1];
    for (int j = 0; j < ${M}_N_LINKS; ++j) {
        ${R}_REAL r = phi[j] * ${P}_deg_;
        sx += ${P}_length_mm_[j] * ${R}_COS_(r);
        sy += ${P}_length_mm_[j] * ${R}_SIN_(r);
        x_mm[j + 1] = ${P}_base_mm_[0] + sx;
        y_mm[j + 1] = ${P}_base_mm_[1] + sy;
    }
    return status;
}
