"""Every sweep point has its own seed, which depends only on the spec's ``seed`` and the point's
id (docs/guide/sweeps.md: "point i draws from seed and i alone, whatever the workers"), and
the point's row records it (drop into tests/sweep/; natural home of SweepSpec tests;
tests/reliability/ works too).

Nothing is simulated: the specs are loaded (each point's scenario is validated by the loader)
and a row is evaluated with ``compute: []`` (no run).
"""

from drake_coop.scenario import dump_scenario
from drake_coop.sweep import load_sweep_text
from drake_coop.sweep.evaluate import evaluate_point

BASE = "scenario: hold_posture\nduration: 0.2\n"
GRID = "parameters:\n  controller.joint_pd.kd: {values: [10.0, 20.0, 30.0]}\n"
DRAWS = "random:\n  controller.joint_pd.kp: {uniform: [300.0, 500.0]}\n"
#: grid points × draws per grid point
N_GRID, N_SAMPLES = 3, 4


def _spec(seed, *, grid=True, samples=N_SAMPLES):
    text = BASE + (GRID if grid else "") + DRAWS + f"samples: {samples}\nseed: {seed}\n"
    return load_sweep_text(text, filename="seeds.yaml")


def test_every_monte_carlo_point_has_its_own_seed():
    points = _spec(7).points()
    assert len(points) == N_GRID * N_SAMPLES
    seeds = [p.seed for p in points]
    assert len(set(seeds)) == len(seeds)  # across the grid and across the draws of one cell
    for g in range(N_GRID):
        cell = seeds[g * N_SAMPLES : (g + 1) * N_SAMPLES]
        assert len(set(cell)) == N_SAMPLES
    assert all(isinstance(s, int) and 0 <= s < 2**32 for s in seeds)


def test_a_grid_only_sweep_gives_every_point_its_own_seed():
    spec = load_sweep_text(BASE + GRID + "seed: 3\n", filename="grid.yaml")
    seeds = [p.seed for p in spec.points()]
    assert len(seeds) == N_GRID and len(set(seeds)) == N_GRID


def test_point_seed_depends_on_the_spec_seed_and_the_point_id_alone():
    a, b = _spec(7).points(), _spec(7).points()
    assert [p.seed for p in a] == [p.seed for p in b]
    assert [p.values for p in a] == [p.values for p in b]
    other = _spec(8).points()
    assert all(p.seed != q.seed for p, q in zip(a, other))
    # point i's seed does not depend on the points after it (more draws, same prefix)
    longer = _spec(7, grid=False, samples=2 * N_SAMPLES).points()
    shorter = _spec(7, grid=False, samples=N_SAMPLES).points()
    assert [p.seed for p in longer[:N_SAMPLES]] == [p.seed for p in shorter]
    assert [p.values for p in longer[:N_SAMPLES]] == [p.values for p in shorter]


def test_the_row_of_a_point_records_its_seed():
    spec = _spec(7)
    p = spec.points()[5]
    task = {
        "point_id": p.point_id,
        "seed": p.seed,
        "values": p.values,
        "scenario_yaml": dump_scenario(spec.point_scenario(p)),
        "name": spec.scenario.name,
        "compute": (),
        "stability": {},
        "seed_state": None,
    }
    row = evaluate_point(task)
    assert row["status"] == "completed", row["error"]
    assert row["point_id"] == 5 and row["seed"] == p.seed
    assert row["controller.joint_pd.kp"] == p.values["controller.joint_pd.kp"]


NOISE = (
    "overrides:\n  faults:\n    - {kind: noise, index: 0, sigma: 0.1, seed: 3}\n"
    "  safety.consistency_monitor: false\n"
)


def test_monte_carlo_points_draw_different_fault_noise():
    spec = load_sweep_text(BASE + NOISE + DRAWS + "samples: 3\nseed: 7\n", filename="n.yaml")
    fault_seeds = [spec.point_scenario(p).faults[0].seed for p in spec.points()]
    assert len(set(fault_seeds)) == len(fault_seeds)
    again = load_sweep_text(BASE + NOISE + DRAWS + "samples: 3\nseed: 7\n", filename="n.yaml")
    assert [again.point_scenario(p).faults[0].seed for p in again.points()] == fault_seeds


def test_a_grid_keeps_the_specs_noise_seed():
    spec = load_sweep_text(BASE + NOISE + GRID, filename="g.yaml")
    assert {spec.point_scenario(p).faults[0].seed for p in spec.points()} == {3}
