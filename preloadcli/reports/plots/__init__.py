"""Figures of a design (the paper's Figs. 5-11) as PNG or SVG files, with matplotlib.

matplotlib is the optional ``plot`` extra (``pip install 'preloadcli[plot]'``); it is imported
inside the functions, on the non-interactive Agg backend, so importing this module costs nothing
and needs no display. Every figure function takes a result object, draws one figure, writes it
into a folder atomically (a temporary file in that folder, then a rename) and returns the path::

    from preloadcli.analysis import solve
    from preloadcli.reports.plots import solve_figures
    from preloadcli.spec import load_spec

    paths = solve_figures(solve(load_spec("specs/wei-simaan-2010-path.yaml")), "out")

Every figure is ``FIGURE_SIZE`` at ``DPI`` (1000 x 600 pixels as PNG), titled with what it
shows and the spec's name; lengths are drawn in mm, angles in deg, forces in N and torques in
N m. Actuators 1, 2 and 3 are drawn solid, dotted and dashed, as in the paper's Figs. 7-9.

The figures by subject: :mod:`.canvas` (what they share), :mod:`.robot`, :mod:`.efforts`,
:mod:`.workspace`, :mod:`.studies`; :mod:`.commands` says which figures each command draws.
"""

from preloadcli.reports.plots.canvas import (
    ACTUATOR_STYLES,
    DPI,
    ELLIPSES_ALONG_PATH,
    FIGURE_SIZE,
    GRID_POINTS_DRAWN,
    INSTALL_HINT,
    SPRING_MARKER,
    SPRING_PLACES,
    plot_folder,
    require_matplotlib,
    wrench_set_text,
)
from preloadcli.reports.plots.commands import (
    Progress,
    check_figures,
    pareto_front,
    solve_figures,
    statics_figures,
    stiffness_figures,
    sweep_figures,
    sweep_objective_figure,
    sweep_pareto_figure,
    synthesis_figures,
)
from preloadcli.reports.plots.efforts import (
    effort_parts_figure,
    force_profile_figure,
    spring_stress_figure,
)
from preloadcli.reports.plots.robot import robot_figure
from preloadcli.reports.plots.studies import (
    conditioning_figure,
    force_ellipses_figure,
    stiffness_ellipses_figure,
    stiffness_indices_figure,
)
from preloadcli.reports.plots.workspace import (
    certificate_figure,
    margin_map_figure,
    preload_sweep_figure,
)

__all__ = [
    "ACTUATOR_STYLES",
    "DPI",
    "ELLIPSES_ALONG_PATH",
    "FIGURE_SIZE",
    "GRID_POINTS_DRAWN",
    "INSTALL_HINT",
    "Progress",
    "SPRING_MARKER",
    "SPRING_PLACES",
    "certificate_figure",
    "check_figures",
    "conditioning_figure",
    "effort_parts_figure",
    "force_ellipses_figure",
    "force_profile_figure",
    "margin_map_figure",
    "pareto_front",
    "plot_folder",
    "preload_sweep_figure",
    "require_matplotlib",
    "robot_figure",
    "solve_figures",
    "spring_stress_figure",
    "statics_figures",
    "stiffness_ellipses_figure",
    "stiffness_figures",
    "stiffness_indices_figure",
    "sweep_figures",
    "sweep_objective_figure",
    "sweep_pareto_figure",
    "synthesis_figures",
    "wrench_set_text",
]
