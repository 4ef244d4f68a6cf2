"""The reports as typed models: the one definition of every report field.

Each command's report is a frozen pydantic model (unknown fields forbidden, like the spec):
:class:`SolveReport` (and :class:`InfeasibleSolveReport` when no design was found),
:class:`CheckReport`, :class:`StaticsReport`, :class:`StiffnessReport` and :class:`BatchReport`.
The JSON report is the model's dump (:func:`preloadcli.reports.output.to_json`); Markdown, the
text tables, JUnit and the figure captions read the same model. ``preload schema --report KIND``
prints a model's JSON Schema (checked in as ``specs/report-KIND.schema.json``), and the field
tables of ``docs/interface.md`` are generated from the field docstrings of its modules
(:mod:`~preloadcli.reports.models.common`, ``design``, ``studies`` and ``runs``).

Units are SI (m, rad, N, N m, N m/rad, N/m) unless a field's name says otherwise
(``assembly_angles_deg``). An actuator effort (a "force" field, epsilon, a margin) is in the
report's ``effort_unit``: N for prismatic actuators (a 3-PRR, a 3-RPR), N m for revolute ones (a
3-RRR). A pose is ``[x, y, theta]`` [m, m, rad], a wrench ``[fx, fy, mz]``
[N, N, N m] applied by the environment to the platform; per-actuator and per-spring triples are
in the order 1, 2, 3.

A report is its analysis result's dump: ``SolveReport.model_validate(result)`` reads each field
from the result's attribute of the same name (``from_attributes``), or from the attribute its
``validation_alias`` names (``min_force`` for ``min_actuator_force``, ``evaluation.epsilon`` for
``epsilon``), nested results becoming the nested models. numpy arrays become lists of numbers
and non-finite numbers null (:data:`Real`); a derived value (an angle in degrees, an energy) is
a property of the result. The fields every report starts with (the format and the version) are
added by :func:`preloadcli.reports.convert.report_of`. A report's JSON read back validates by
the field names.

To add a field: declare it on the model with a docstring, give the result an attribute (or a
property) of that name, and regenerate the checked-in schemas and field tables
(``python -m preloadcli.reports.schema``); a test fails until they are up to date.
"""

from __future__ import annotations

from preloadcli.reports.models.common import (
    REPORT_SCHEMA_VERSION,
    BacklashEvent,
    CaseMargin,
    CertificateReport,
    Counterexample,
    DesignReport,
    LimitsReport,
    ManufacturedDimension,
    MotionReport,
    ReportModel,
    SpringLimitReport,
    SpringPartReport,
    SpringsReport,
    ToleranceSampleReport,
    UndecidedBoxReport,
    With,
    report_of,
)
from preloadcli.reports.models.design import (
    BacklashConstraint,
    BoundaryCheck,
    CertificationPrice,
    CheckReport,
    CheckTask,
    InfeasibleSolveReport,
    MarginMap,
    MonteCarloReport,
    PaperComparison,
    RequirementReport,
    RobustReport,
    SolveReport,
    SolveTask,
    SpringLimitConstraint,
)
from preloadcli.reports.models.runs import (
    BatchEntry,
    BatchReport,
    BatchRun,
    BatchTotals,
    DesignRow,
    SweepParameter,
    SweepReport,
    SweepRow,
    SweepTotals,
    SynthesisBest,
    SynthesisFree,
    SynthesisGeneration,
    SynthesisReport,
)
from preloadcli.reports.models.studies import (
    NearSingularity,
    SingularityReport,
    SpiReport,
    StaticsMap,
    StaticsReport,
    StiffnessReport,
    StudyReport,
    StudyTask,
    SummaryEntry,
)

__all__ = [
    "REPORT_SCHEMA_VERSION",
    "BacklashConstraint",
    "BacklashEvent",
    "BatchEntry",
    "BatchReport",
    "BatchRun",
    "BatchTotals",
    "BoundaryCheck",
    "CaseMargin",
    "CertificateReport",
    "CertificationPrice",
    "CheckReport",
    "CheckTask",
    "Counterexample",
    "ManufacturedDimension",
    "DesignReport",
    "DesignRow",
    "InfeasibleSolveReport",
    "LimitsReport",
    "SpringLimitReport",
    "SpringPartReport",
    "SpringsReport",
    "MarginMap",
    "MonteCarloReport",
    "MotionReport",
    "NearSingularity",
    "PaperComparison",
    "Report",
    "ReportModel",
    "RequirementReport",
    "RobustReport",
    "SingularityReport",
    "SolveReport",
    "SolveTask",
    "SpiReport",
    "SpringLimitConstraint",
    "StaticsMap",
    "StaticsReport",
    "StiffnessReport",
    "StudyReport",
    "StudyTask",
    "SummaryEntry",
    "SweepParameter",
    "SweepReport",
    "SweepRow",
    "SweepTotals",
    "SynthesisBest",
    "SynthesisFree",
    "SynthesisGeneration",
    "SynthesisReport",
    "ToleranceSampleReport",
    "UndecidedBoxReport",
    "With",
    "report_of",
]


Report = SolveReport | InfeasibleSolveReport | CheckReport | StaticsReport | StiffnessReport
"""A report of one spec."""
