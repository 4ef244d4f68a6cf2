"""Soundness campaign (seeded, small): ``check`` never calls a design backlash-free that an
independent Monte Carlo statics simulation breaks, and every backlash it reports is confirmed by
solving Eq. 20 directly at the reported pose under the reported wrench.

The oracle (:mod:`tests.soundness`) shares no code with the package's kinematics, Jacobians or
closed form. ``benchmarks/soundness_campaign.py --cases N`` runs the same campaign larger.
"""

from __future__ import annotations

import numpy as np
import pytest

from preloadcli.analysis import build_model, home_spring_angles
from preloadcli.errors import InfeasibleError, SpecError
from preloadcli.spec import spec_from_dict
from tests.soundness import actuator_forces, jacobians, random_spec, run_case

CASES = 300
SEED = 20100901


def test_check_verdicts_survive_an_independent_statics_simulation() -> None:
    rng = np.random.default_rng(SEED)
    outcomes = [run_case(rng, samples=150) for _ in range(CASES)]
    free = [o for o in outcomes if o.verdict == "backlash-free"]
    unsafe = [o for o in outcomes if o.verdict == "unsafe"]
    false_free = [o.notes for o in free if o.false_free]
    false_unsafe = [o.notes for o in unsafe if o.false_unsafe]
    assert false_free == [], false_free
    assert false_unsafe == [], false_unsafe
    # The campaign has teeth: both verdicts occur often, every unsafe verdict came with its
    # events, and the sampling itself finds backlash in most designs check calls unsafe.
    assert len(free) >= CASES // 5 and len(unsafe) >= CASES // 5, (len(free), len(unsafe))
    assert all(o.events >= 1 for o in unsafe)
    found = sum(o.lowest_sampled < -o.epsilon for o in unsafe)
    assert found >= 0.8 * len(unsafe)
    # Sampling never beats the closed-form worst case of a backlash-free design.
    assert all(o.lowest_sampled >= o.closed_form - 1e-6 * (1 + abs(o.closed_form)) for o in free)


#: Random cases the oracle's mutation check draws at most, and how many must be usable.
ORACLE_ATTEMPTS = 40
ORACLE_CASES = 10


def test_the_oracle_would_catch_a_wrong_verdict() -> None:
    """Mutation check of the oracle: preloads far below the optimum must show backlash in the
    simulation, and its finite-difference Jacobians match the package's (so that a false
    verdict could not hide in an oracle error).

    A random case may be invalid or infeasible and is then skipped (and counted); any other
    error fails the test, and so do too many skips, so that a solve that always raises cannot
    make the test pass or hang."""
    from preloadcli.analysis import solve
    from preloadcli.tasks import task_poses

    rng = np.random.default_rng(7)
    checked, skipped = 0, []
    for _ in range(ORACLE_ATTEMPTS):
        if checked == ORACLE_CASES:
            break
        data = random_spec(rng)
        try:
            loaded = spec_from_dict(data)
            solved = solve(loaded, certify=False)
        except (SpecError, InfeasibleError) as error:  # an invalid or infeasible random case
            skipped.append(str(error).splitlines()[0])
            continue
        optimum, home = solved.preloads, np.asarray(solved.home_pose)
        poses = np.asarray(task_poses(loaded.spec.task, loaded.base_dir).poses)
        spec = loaded.spec
        model = build_model(spec, poses, home_spring_angles(spec, home), ordered=False)
        j, j_psi_q = jacobians(data["robot"], poses)
        assert np.allclose(j, model.j, rtol=1e-6, atol=1e-6 * np.abs(model.j).max())
        scale = np.abs(model.j_psi_q).max()
        assert np.allclose(j_psi_q, model.j_psi_q, rtol=1e-5, atol=1e-6 * scale)
        weak = optimum - 5.0 * (1.0 + np.abs(optimum))  # far too little preload
        forces = actuator_forces(data, weak, home, poses, np.zeros((1, 3)))
        assert forces.min() < -spec.actuators.epsilon
        checked += 1
    assert checked == ORACLE_CASES, (
        f"only {checked} of {ORACLE_CASES} cases in {ORACLE_ATTEMPTS} draws; skipped: {skipped}"
    )


def test_the_oracle_check_fails_when_every_solve_raises(monkeypatch: pytest.MonkeyPatch) -> None:
    """The bound above has teeth: a solve that always raises fails the check, it does not
    loop."""
    import preloadcli.analysis

    def refuse(*args: object, **kwargs: object) -> None:
        raise SpecError("refused")

    monkeypatch.setattr(preloadcli.analysis, "solve", refuse)
    with pytest.raises(AssertionError, match=f"only 0 of {ORACLE_CASES} cases"):
        test_the_oracle_would_catch_a_wrong_verdict()
