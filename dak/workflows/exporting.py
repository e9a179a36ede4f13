"""Exporting a model file for a controller: what ``dak export`` does."""

from __future__ import annotations

from pathlib import Path


def export_file(
    model_path: Path,
    output: Path,
    lang: str = "c",
    gripper_base_gap_mm: float | None = None,
    pad_thickness_mm: float = 0.0,
    prefix: str = "dak",
) -> Path:
    """Write the C99 header of the model in ``model_path`` (:func:`dak.export.export_c`) to ``output``.

    The header records the command that made it, as ``dak export`` would be typed for these values.

    Raises
    ------
    DataError
        For a missing or malformed model file, or an output folder that does not exist.
    UsageError
        For a prefix that is not a C identifier, or a language other than ``c``.
    """
    import re

    from dak.core._files import writable_folder
    from dak.core.exceptions import OpeningError, UsageError
    from dak.core.modelfile import load_model
    from dak.export import export_c

    if lang != "c":
        raise UsageError(f"--lang must be c, not {lang!r}")
    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", prefix):
        raise UsageError(f"--prefix {prefix!r} is not a C identifier")
    if pad_thickness_mm < 0:
        raise UsageError(f"--pad-thickness-mm must be >= 0, not {pad_thickness_mm:g}")
    if gripper_base_gap_mm is not None and not gripper_base_gap_mm > 0:
        raise UsageError(f"--gripper-base-gap-mm must be positive, not {gripper_base_gap_mm:g}")
    model_path, output = Path(model_path), Path(output)
    writable_folder(output)
    model = load_model(model_path)
    command = f"dak export {model_path.name} --lang {lang} -o {output.name}"
    if gripper_base_gap_mm is not None:
        command += f" --gripper-base-gap-mm {gripper_base_gap_mm:g} --pad-thickness-mm {pad_thickness_mm:g}"
    if prefix != "dak":
        command += f" --prefix {prefix}"
    try:
        export_c(model, output, gripper_base_gap_mm, pad_thickness_mm, prefix, model_path, command)
    except OpeningError as exc:  # the fingers meet on this mount: said with the option that sets it
        raise OpeningError(str(exc).replace("gripper_base_gap_mm", "--gripper-base-gap-mm", 1)) from None
    return output
