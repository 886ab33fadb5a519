"""The warehouse scenario of the paper's section 6.2: an AGV between storage
racks with load-dependent limits (Table 2), optimal turns F and N, Table 3;
and, at fleet scale, the travel-time matrix of a whole floor
(:mod:`.floor`, :mod:`.lanegraph`, :mod:`.corner`, :mod:`.matrix`)."""

from __future__ import annotations

from .layout import (
    LOADED_LIMITS,
    UNLOADED_LIMITS,
    Layout,
    default_layout,
    layout_from_mapping,
    load_layout,
)
from .floor import FloorPlan, default_floor, floor_from_mapping, floor_from_movingai, load_floor
from .matrix import LegResult, LegVerificationError, MatrixOptions, MatrixResult, compute_matrix
from .matrix_report import write_matrix_outputs
from .report import layout_json, write_study_outputs
from .study import (
    CASES,
    StudyResult,
    Table3Row,
    TurnOptimum,
    leg_trajectory,
    optimize_turn,
    run_study,
    table3_csv_rows,
    table3_markdown,
)
from .turns import TurnShape, leg_clearance, leg_path, turn_curves

__all__ = [
    "CASES",
    "FloorPlan",
    "LegResult",
    "LegVerificationError",
    "MatrixOptions",
    "MatrixResult",
    "compute_matrix",
    "default_floor",
    "floor_from_mapping",
    "floor_from_movingai",
    "load_floor",
    "write_matrix_outputs",
    "LOADED_LIMITS",
    "UNLOADED_LIMITS",
    "Layout",
    "StudyResult",
    "Table3Row",
    "TurnOptimum",
    "TurnShape",
    "default_layout",
    "layout_from_mapping",
    "layout_json",
    "leg_clearance",
    "leg_path",
    "leg_trajectory",
    "load_layout",
    "optimize_turn",
    "run_study",
    "table3_csv_rows",
    "table3_markdown",
    "turn_curves",
    "write_study_outputs",
]
