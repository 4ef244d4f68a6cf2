"""The captions of the figures preloadcli draws, by file name (for Markdown reports and the
figures' own titles), and the words about a result that the text and Markdown reports and the
command line's messages share; text only, so that a report names its figures without
matplotlib."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from preloadcli.reports.models import CertificateReport

__all__ = ["CAPTIONS", "figure_caption", "undecided_text"]

#: Captions of the figures, by file stem (the Markdown report's ``![caption](path)``).
CAPTIONS = {
    "robot": "The robot at the home (mounting) pose with the task",
    "springs": "Torque and largest stress of each spring part along the task against the "
    "allowable stress (strength over limits.stress_safety)",
    "forces": "Actuator forces along the path under the worst admissible wrench and each case "
    "(Figs. 7-9); shaded: below -epsilon, backlash onset",
    "boundary-forces": "Actuator forces along the workspace boundary under the worst admissible "
    "wrench and each case; shaded: below -epsilon, backlash onset",
    "efforts": "The worst actuator efforts along the path and their parts: the springs', the "
    "worst admissible wrench's and the motion's (a robot with mass; docs/dynamics.md)",
    "margin-map": "Backlash margin over the workspace and the limiting actuator, worst pose marked",
    "preload-vs-radius": "Required preload against circle radius (Table 3)",
    "force-ellipses": "Force ellipses of J^T and J^T J_psi_q^T along the path (Fig. 5)",
    "conditioning": "Manipulability ratio and inverse condition numbers along the path (Fig. 6)",
    "stiffness-ellipses": "Translational stiffness ellipses with and without flexures (Fig. 10)",
    "stiffness-indices": "Stiffness performance indices SPI 1-4 along the path (Fig. 11)",
    "objective": "The sweep's objective over its varied values (designs that pass)",
    "pareto": "Spring energy against the least stiffness index: every passing design, the "
    "Pareto front joined",
    "convergence": "The synthesis's best score after each generation",
}


def figure_caption(path: str | Path) -> str:
    """The caption of a figure file written here (by its stem, without the command prefix)."""
    stem = Path(path).stem
    for prefix in ("solve-", "check-", "statics-", "stiffness-", "sweep-", "synthesize-"):
        if stem.startswith(prefix) and stem[len(prefix) :] in CAPTIONS:
            return CAPTIONS[stem[len(prefix) :]]
    return CAPTIONS.get(stem, stem.replace("-", " "))


def undecided_text(certificate: CertificateReport) -> str:
    """An undecided certificate in words: how many boxes could be proven neither way and why,
    the budget to raise, and the share of the task-and-tolerance volume that is proven."""
    why = ", ".join(certificate.reasons) or "unproven boxes"
    budget = f"; raise {certificate.raise_budget}" if certificate.raise_budget else ""
    return (
        f"{certificate.undecided_boxes} boxes could be proven neither way ({why}){budget}; "
        f"{100 * certificate.proven_share:.1f} % of the task-and-tolerance volume is proven"
    )
