
/* ---- the gripper: two opposed fingers, bases ${base_gap_text} mm apart, pads ${pad_text} mm (dak.Gripper) ---- */
#define ${M}_GRIPPER_BASE_GAP_MM ${base_gap_mm}
#define ${M}_PAD_THICKNESS_MM ${pad_thickness_mm}
#define ${M}_OPENING_MIN_MM ${opening_min_mm}
#define ${M}_OPENING_MAX_MM ${opening_max_mm}
#define ${M}_INVERSE_TABLE_SIZE ${table_size}
#define ${M}_MAX_ITERATIONS 60

/* the gap vector tip_0 - tip_1 = dB + dR (u, v), with (u, v) a finger's tip relative to its A0 */
static const ${R}_REAL ${P}_dR_[4] = ${dR};
static const ${R}_REAL ${P}_dB_[2] = ${dB};
/* the inverse opening on a grid: widths (increasing), pressures, d pressure / d width */
static const ${R}_REAL ${P}_inv_w_[${M}_INVERSE_TABLE_SIZE] = ${inv_w};
static const ${R}_REAL ${P}_inv_p_[${M}_INVERSE_TABLE_SIZE] = ${inv_p};
static const ${R}_REAL ${P}_inv_dpdw_[${M}_INVERSE_TABLE_SIZE] = ${inv_dpdw};

/* fingertip gap (mm) and its derivative d gap / d P (mm/bar) at a pressure, no range check */
static inline void ${P}_gap_and_slope_(${R}_REAL p, ${R}_REAL *gap, ${R}_REAL *slope)
{
    ${R}_REAL u = 0, v = 0, du = 0, dv = 0, phi_r = 0, dphi_r = 0;
    for (int j = 0; j < ${M}_N_LINKS; ++j) {
        ${R}_REAL phi = 0, dphi = 0;
        for (int k = 0; k <= ${M}_ORDER; ++k) { /* value and derivative by Horner's scheme */
            dphi = dphi * p + phi;
            phi = phi * p + ${P}_coef_[j][k];
        }
        phi_r = phi * ${P}_deg_;
        dphi_r = dphi * ${P}_deg_;
        ${R}_REAL c = ${R}_COS_(phi_r), s = ${R}_SIN_(phi_r);
        u += ${P}_length_mm_[j] * c;
        v += ${P}_length_mm_[j] * s;
        du -= ${P}_length_mm_[j] * s * dphi_r;
        dv += ${P}_length_mm_[j] * c * dphi_r;
    }
    if (${M}_PAD_THICKNESS_MM != 0) { /* the gripping surface stands off the last link by the pad */
        ${R}_REAL c = ${R}_COS_(phi_r), s = ${R}_SIN_(phi_r), t = (${R}_REAL)${M}_PAD_THICKNESS_MM;
        u -= t * s;
        v += t * c;
        du -= t * c * dphi_r;
        dv -= t * s * dphi_r;
    }
    ${R}_REAL gx = ${P}_dB_[0] + ${P}_dR_[0] * u + ${P}_dR_[1] * v;
    ${R}_REAL gy = ${P}_dB_[1] + ${P}_dR_[2] * u + ${P}_dR_[3] * v;
    ${R}_REAL dgx = ${P}_dR_[0] * du + ${P}_dR_[1] * dv;
    ${R}_REAL dgy = ${P}_dR_[2] * du + ${P}_dR_[3] * dv;
    *gap = ${R}_SQRT_(gx * gx + gy * gy);
    *slope = (gx * dgx + gy * dgy) / *gap;
}

/* the gripper's opening: the distance between the two fingertips (mm) */
static inline int ${P}_opening(${R}_REAL pressure_bar, ${R}_REAL *tip_gap_mm)
{
    ${R}_REAL slope;
    int status = ${P}_status_(pressure_bar);
    if (status < 0) return status;
    ${P}_gap_and_slope_(pressure_bar, tip_gap_mm, &slope);
    return status;
}

/* the pressure (bar) at which the opening is opening_mm: 0, or -1 for NaN, 2 for an unreachable opening
 * (outputs untouched). A cubic Hermite start from the table, then Newton steps kept inside a bracket
 * that bisection shrinks; at most ${M}_MAX_ITERATIONS steps, never outside the calibrated range. */
static inline int ${P}_pressure_for_opening(${R}_REAL opening_mm, ${R}_REAL *pressure_bar)
{
    if (isnan(opening_mm)) return -1;
    if (opening_mm < (${R}_REAL)${M}_OPENING_MIN_MM || opening_mm > (${R}_REAL)${M}_OPENING_MAX_MM) return 2;
    int lo = 0, hi = ${M}_INVERSE_TABLE_SIZE - 1;
    while (hi - lo > 1) { /* the table's interval holding the target */
        int mid = (lo + hi) / 2;
        if (${P}_inv_w_[mid] <= opening_mm) lo = mid; else hi = mid;
    }
    ${R}_REAL h = ${P}_inv_w_[hi] - ${P}_inv_w_[lo], t = (opening_mm - ${P}_inv_w_[lo]) / h;
    ${R}_REAL t2 = t * t, t3 = t2 * t;
    ${R}_REAL p = (2 * t3 - 3 * t2 + 1) * ${P}_inv_p_[lo] + (t3 - 2 * t2 + t) * h * ${P}_inv_dpdw_[lo]
        + (-2 * t3 + 3 * t2) * ${P}_inv_p_[hi] + (t3 - t2) * h * ${P}_inv_dpdw_[hi];
    ${R}_REAL a = ${P}_inv_p_[lo], b = ${P}_inv_p_[hi]; /* the pressures bracketing the root */
    if (a > b) { ${R}_REAL swap = a; a = b; b = swap; }
    for (int i = 0; i < ${M}_MAX_ITERATIONS; ++i) {
        if (!(p >= a && p <= b)) p = (a + b) / 2;
        ${R}_REAL gap, slope;
        ${P}_gap_and_slope_(p, &gap, &slope);
        ${R}_REAL f = gap - opening_mm;
        /* the opening is monotone: its sign against the slope's tells which side the root is on */
        if ((f > 0) == (slope > 0)) b = p; else a = p;
        ${R}_REAL step = (slope != 0) ? f / slope : (b - a);
        ${R}_REAL next = p - step;
        if (!(next >= a && next <= b)) next = (a + b) / 2;
        if (${R}_FABS_(next - p) <= ${R}_P_TOL_BAR_) { p = next; break; }
        p = next;
    }
    if (p < (${R}_REAL)${M}_P_MIN_BAR) p = (${R}_REAL)${M}_P_MIN_BAR;
    if (p > (${R}_REAL)${M}_P_MAX_BAR) p = (${R}_REAL)${M}_P_MAX_BAR;
    *pressure_bar = p;
    return 0;
}
