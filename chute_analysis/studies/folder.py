"""What every study command checks before it runs: its folder, and its optional dispersions.

:func:`open_study_folder` refuses to mix studies in one ``--out`` folder and says what a
``--resume`` would change; :func:`optional_dispersions` reads ``--dispersions FILE
--runs N`` of the studies where they are optional (``chute sweep``, ``chute optimize``).
Both raise :class:`~chute_common.errors.UserError` (exit 2) or, for the dispersion file,
:class:`~chute_common.errors.ConfigError`.
"""
from __future__ import annotations

import json
from pathlib import Path

from chute_common.errors import UserError

from chute_analysis.studies.dispersions import check_extremes, load_dispersions

__all__ = ["open_study_folder", "optional_dispersions"]


def _as_json(v):
    return json.loads(json.dumps(v, default=str))


def open_study_folder(out, meta: dict, *, resume: bool, same, what: str) -> dict | None:
    """The ``study.json`` already in ``out`` (a study to resume), or None (a new one).

    Parameters
    ----------
    out : the ``--out`` folder (it need not exist).
    meta : the study.json this command would write.
    resume : ``--resume`` was given.
    same : the keys of ``meta`` a resumed study must share with the one in ``out``
        (compared as JSON values).
    what : the study's name in messages (``study``, ``sweep``, ``optimization``).

    Refused: ``out`` is a file; it holds a study and ``resume`` is not set, or the study
    it holds differs in a ``same`` key; it holds other files and no study.
    """
    out = Path(out)
    study_file = out / "study.json"
    if out.exists() and not out.is_dir():
        raise UserError(f"--out {out}: exists and is not a folder")
    if study_file.exists():
        old = json.loads(study_file.read_text())
        if not resume:
            raise UserError(f"--out {out}: holds a study already (use --resume to complete "
                            "it, or choose another folder)")
        for k in same:
            if old.get(k) != _as_json(meta.get(k)):
                raise UserError(f"--resume {out}: its {what} has a different {k} "
                                f"({old.get(k)!r} there, {meta.get(k)!r} now)")
        return old
    if out.exists() and any(out.iterdir()):
        raise UserError(f"--out {out}: not empty (choose a new folder)")
    return None


def optional_dispersions(dispersions_path, runs, case):
    """The loaded dispersion file of ``--dispersions FILE --runs N``, or None without
    either; each needs the other (N >= 1), and the file's bounded entries must keep
    ``case`` (a :class:`~chute_analysis.studies.case_runs.Case`) valid at their extremes."""
    if dispersions_path is None:
        if runs is not None:
            raise UserError("--runs needs --dispersions FILE")
        return None
    if runs is None or runs < 1:
        raise UserError("--dispersions needs --runs N (N >= 1)")
    if not Path(dispersions_path).is_file():
        raise UserError(f"--dispersions {dispersions_path}: no such file")
    disp = load_dispersions(dispersions_path, case.data, case.source)
    check_extremes(disp, case)
    return disp
