"""Synthetic run directories in the project's exact formats (dump, log, run.json), with known
answers. Used by the tests and the benchmark; nothing here is a simulation."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from mbs import physics
from mbs.io.rundir import LOG_FILES, RunDir, Status, SweepDir

from . import formulas

from .reader import EXTRA_COLUMNS  # noqa: F401  (documents the columns written below)

DUMP_HEADER = "id type radius x y z vx vy vz u_fluid v_fluid drag_u drag_v"

# Table 1 of the paper (model.md s6)
TABLE1_D = (0.35e-3, 0.92e-3, 1.68e-3, 2.44e-3, 4.47e-3)
TABLE1_N = (493, 154, 126, 81, 16)


def class_list(diameters, counts, dimension: int = 2) -> list[dict]:
    """Classes with f0 by area (2-D) or by volume (3-D)."""
    total = sum(n * d ** dimension for d, n in zip(diameters, counts))
    return [{"type": i + 1, "d": d, "n": n, "f0": n * d ** dimension / total if total else 0.0}
            for i, (d, n) in enumerate(zip(diameters, counts))]


def write_dump(path: Path, steps, types, radius, positions, velocities, box_lo, box_hi,
               extra=None, precision: int = 10) -> None:
    """positions/velocities: arrays (n_frames, n_atoms, 2 or 3) or callables step -> (n_atoms,
    2 or 3); with two columns (a 2-D run) z and vz are written as 0."""
    n = len(types)
    extra = np.zeros((n, 4)) if extra is None else np.asarray(extra)
    ids = np.arange(1, n + 1)
    fmt = f"%.{precision}g"
    with open(path, "w") as f:
        for k, step in enumerate(steps):
            pos = positions(step) if callable(positions) else positions[k]
            vel = velocities(step) if callable(velocities) else velocities[k]
            f.write(f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{n}\n"
                    "ITEM: BOX BOUNDS pp ff pp\n")
            for lo, hi in zip(box_lo, box_hi):
                f.write(f"{lo:.16e} {hi:.16e}\n")
            f.write(f"ITEM: ATOMS {DUMP_HEADER}\n")
            pos, vel = _three_columns(pos), _three_columns(vel)
            table = np.column_stack([ids, types, radius, pos, vel, extra])
            np.savetxt(f, table, fmt=["%d", "%d"] + [fmt] * 11)


def _three_columns(a) -> np.ndarray:
    a = np.asarray(a, dtype=float)
    return a if a.shape[1] == 3 else np.column_stack([a, np.zeros(len(a))])


def write_log(path: Path, blocks: list[dict[str, np.ndarray]]) -> None:
    """A log.lammps with one thermo table per block (columns as given)."""
    with open(path, "w") as f:
        f.write("LAMMPS (22 Jul 2025 - Update 4)\n")
        for block in blocks:
            names = list(block)
            f.write("Per MPI rank memory allocation (min/avg/max) = 5 | 5 | 5 Mbytes\n")
            f.write("   " + "   ".join(names) + "\n")
            for row in zip(*[block[k] for k in names]):
                f.write(" ".join(f"{v:.10g}" for v in row) + "\n")
            f.write(f"Loop time of 1.0 on 1 procs for {len(block[names[0]])} steps\n\n")


def write_run_json(path: Path, classes: list[dict], dt: float, length: float, width: float = 0.0,
                   **extra) -> None:
    """run.json of a 2-D run, or of a 3-D one when width > 0."""
    d_m = sum(c["f0"] * c["d"] for c in classes)
    domain = {"length": length, "dimension": 3, "width": width} if width > 0 else \
        {"length": length, "dimension": 2}
    info = {"status": Status.FINISHED, "error": None, "tau_star": 0.1, "ustar": None, "seed": 1,
            "d_m": d_m, "classes": classes, "domain": domain,
            "dt": dt, "dump_interval": 100, "spinup_time": 0.0, "run_time": 1.0,
            "material": {"rho": 1000.0, "s": 2.65, "c_m": 0.5}, "contact_mode": "hooke",
            "dump_file": RunDir.DUMP, "log_file": LOG_FILES["lammps"]}
    info.update(extra)
    if info["ustar"] is None:       # the deck's: from the d_m the record gives
        info["ustar"] = physics.shear_velocity(info["tau_star"], info["d_m"])
    path.write_text(json.dumps(info, indent=2))


def random_bed(n_per_class, diameters, length, rng, y0=0.0):
    """Grains on a jittered lattice: (types, radius, positions (n, 2)); no overlaps needed."""
    types = np.repeat(np.arange(1, len(diameters) + 1), n_per_class)
    radius = 0.5 * np.repeat(diameters, n_per_class)
    n = len(types)
    per_row = max(1, int(np.sqrt(n * 4)))
    x = (np.arange(n) % per_row + 0.5) / per_row * length
    y = y0 + (np.arange(n) // per_row) * max(diameters) * 0.6 + rng.uniform(0, 1e-4, n)
    return types, radius, np.column_stack([x, y])


LENGTH = 0.05           # m
DT = 1e-5               # s
DUMP_EVERY = 100        # steps


def make_run(run_dir: Path, n_per_class=(20, 10, 8, 6, 3), diameters=TABLE1_D,
             speeds=(0.05, 0.04, 0.03, 0.02, 0.01), n_frames=40, velocity=None, positions=None,
             y_b=0.006, box_lo=(0.0, 0.001, -1e-3), box_hi=(LENGTH, 0.05, 1e-3),
             run_classes=None, **run_json) -> Path:
    """A run dir whose grains of class i all move at speeds[i] (or velocity(step) -> (n, 2))."""
    run_dir.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(0)
    types, radius, pos = random_bed(list(n_per_class), list(diameters), LENGTH, rng, y0=0.002)
    if velocity is None:
        u = np.repeat(speeds, n_per_class)
        vel = np.column_stack([u, np.zeros_like(u)])
        velocity = lambda step: vel          # noqa: E731
    steps = np.arange(n_frames) * DUMP_EVERY
    write_dump(RunDir(run_dir).dump, steps, types, radius,
               positions or (lambda s: pos), velocity, box_lo, box_hi)
    write_log(RunDir(run_dir).log(), [{"Step": steps, "Time": steps * DT,
                                        "y_b": np.full(n_frames, y_b),
                                        "k_s": np.full(n_frames, 0.003)}])
    classes = run_classes or class_list(diameters, n_per_class)
    write_run_json(RunDir(run_dir).record, classes, DT, LENGTH, **run_json)
    return run_dir


# the sinking layer (make_sinking_layer): fines of d 1 mm over coarse grains of 2 mm, the depth
# unit d_m set to 2 mm in run.json so that the profile bins (0.5 d_m) are 1 mm high
LAYER_D = (1.0e-3, 2.0e-3)
LAYER_LENGTH = 0.010                # m; 10 fines or 5 coarse grains touching along it
LAYER_Y_B0 = 0.002                  # m, the coarse grains' tops: bin edges at whole mm
LAYER_FINE_Y0 = 0.0025              # m, the fines' centres at t = 0


def make_sinking_layer(run_dir: Path, dimension: int = 2, n_frames: int = 21,
                       frame_time: float = 0.05, sink: float = 1.0e-4) -> Path:
    """A run dir of a layer of fines sinking at `sink` m per frame through a layer of coarse
    grains that stays put: coarse grains (d 2 mm) touching in a row (2-D) or on a square
    lattice (3-D) with centres 1 mm above the box floor, fines (d 1 mm) touching in a row or
    lattice with centres at 2.5 mm - sink x frame. Overlaps are allowed (nothing here is
    simulated). In 2-D and in 3-D the fines hold half the coarse grains' solid, so the fines are
    half of the solid in the bin 1-2 mm when their centres are at 1.5 mm."""
    run_dir.mkdir(parents=True, exist_ok=True)
    d_fine, d_coarse = LAYER_D
    n_x_fine, n_x_coarse = int(round(LAYER_LENGTH / d_fine)), int(round(LAYER_LENGTH / d_coarse))
    grids = []
    for d, n_x in ((d_fine, n_x_fine), (d_coarse, n_x_coarse)):
        axis = (np.arange(n_x) + 0.5) * d
        if dimension == 3:
            gx, gy = np.meshgrid(axis, axis, indexing="ij")
            grids.append(np.column_stack([gx.ravel(), gy.ravel()]))
        else:
            grids.append(axis[:, None])
    n_fine, n_coarse = len(grids[0]), len(grids[1])
    types = np.repeat([1, 2], [n_fine, n_coarse])
    radius = 0.5 * np.repeat(LAYER_D, [n_fine, n_coarse])
    plan = np.vstack(grids)

    def positions(step):
        k = step // DUMP_EVERY
        height = np.concatenate([np.full(n_fine, LAYER_FINE_Y0 - sink * k),
                                 np.full(n_coarse, 0.5 * d_coarse)])
        return np.column_stack([plan, height])

    vel = np.zeros((len(types), dimension))
    steps = np.arange(n_frames) * DUMP_EVERY
    dt = frame_time / DUMP_EVERY
    box_hi = (LAYER_LENGTH, 0.02, 1e-3) if dimension == 2 else (LAYER_LENGTH, LAYER_LENGTH, 0.02)
    box_lo = (0.0, 0.0, -1e-3) if dimension == 2 else (0.0, 0.0, 0.0)
    write_dump(RunDir(run_dir).dump, steps, types, radius, positions, lambda s: vel, box_lo, box_hi)
    write_log(RunDir(run_dir).log(), [{"Step": steps, "Time": steps * dt,
                                               "y_b": np.full(n_frames, LAYER_Y_B0),
                                               "k_s": np.full(n_frames, d_coarse)}])
    classes = class_list(LAYER_D, (n_fine, n_coarse), dimension)
    write_run_json(RunDir(run_dir).record, classes, dt, LAYER_LENGTH,
                   LAYER_LENGTH if dimension == 3 else 0.0, d_m=2.0e-3)
    return run_dir


CREEP = 1e-8           # a bed at rest (make_sweep's starts): this fraction of its rate, rising


def make_sweep(sweep_dir: Path, tau_stars=(0.03, 0.045, 0.06, 0.1, 0.2, 0.4, 0.6),
               n_per_class=(40, 14, 10, 8, 3), n_frames=40, noise=0.05, seed=0,
               replicates: int = 1, bed_factors=None, starts=None) -> Path:
    """A sweep whose class-i grains move so that q*_Bi follows Ashida-Michiue with
    tau*_ci = tau*_cm * AM ratio (known answer for the thresholds), with `noise` relative jitter
    per frame so block averaging has something to do. Grains sit still in place; velocities
    decay with depth below the bed so the profiles and exchange layer are not trivial.
    With replicates N > 1 the runs are tau_X_r1 .. rN (as `mbs sweep` names them), replicate k's
    rates bed_factors[k - 1] times Ashida-Michiue's (a known spread between the beds). starts:
    (tau*, k) -> the frame where that run's bed starts moving; before it the bed is at rest,
    every grain creeping at CREEP of its rate times the frame number (far below the run's
    detection limit, and trending: no steady window); a frame past the last: never within the
    run."""
    sweep_dir.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(seed)
    classes = class_list(TABLE1_D, n_per_class)
    d = np.array(TABLE1_D)
    d_m = sum(c["f0"] * c["d"] for c in classes)
    types, radius, pos = random_bed(list(n_per_class), list(TABLE1_D), LENGTH, rng, y0=0.002)
    y_b0 = float(np.percentile(pos[:, 1], 80))
    depth = (y_b0 - pos[:, 1]) / d_m
    factors = list(bed_factors or [1.0] * replicates)
    steps = np.arange(n_frames) * DUMP_EVERY
    for tau in tau_stars:
        ustar = physics.shear_velocity(tau, d_m)
        tau_i = ustar ** 2 / ((physics.SPECIFIC_GRAVITY - 1) * physics.GRAVITY * d)
        tc_i = formulas.ashida_michiue_class_threshold(d / d_m)
        q_star = formulas.ashida_michiue_bedload(tau_i, tc_i)
        f0 = np.array([c["f0"] for c in classes])
        q = q_star * f0 * np.sqrt((physics.SPECIFIC_GRAVITY - 1) * physics.GRAVITY * d ** 3)
        # depth decay exp(-depth / (0.5 + 5 tau)) (thicker exchange layer at higher tau*), scaled so
        # each class carries exactly q_i
        shape = np.exp(-np.clip(depth, 0, None) / (0.5 + 5 * tau))
        cls = types - 1
        weight = np.bincount(cls, weights=physics.A2 * (2 * radius) ** 2 * shape, minlength=5)
        u = shape * (q * LENGTH / weight)[cls]
        for k in range(1, replicates + 1):
            run_dir = sweep_dir / SweepDir.run_name(tau, k, replicates)
            run_dir.mkdir(exist_ok=True)
            jitter = 1 + noise * rng.standard_normal((n_frames, 1))
            start = (starts or {}).get((tau, k), 0)
            jitter[:start] = CREEP * (1 + np.arange(min(start, n_frames)))[:, None]
            vel = np.zeros((n_frames, len(types), 2))
            vel[:, :, 0] = factors[k - 1] * u[None, :] * jitter
            write_dump(RunDir(run_dir).dump, steps, types, radius,
                       np.repeat(pos[None], n_frames, axis=0), vel, (0.0, 0.0, -1e-3),
                       (LENGTH, 0.05, 1e-3))
            write_log(RunDir(run_dir).log(), [{"Step": steps, "Time": steps * DT,
                                                "y_b": np.full(n_frames, y_b0),
                                                "k_s": np.full(n_frames, 0.003)}])
            write_run_json(RunDir(run_dir).record, classes, DT, LENGTH, tau_star=tau,
                           ustar=ustar, seed=k)
    SweepDir(sweep_dir).record.write_text(json.dumps({"tau_stars": list(tau_stars),
                                                      "synthetic": True}))
    return sweep_dir


if __name__ == "__main__":      # python -m mbs.post.synthetic SWEEP_DIR: a demo sweep for `mbs report`
    import sys
    print(make_sweep(Path(sys.argv[1] if len(sys.argv) > 1 else "synthetic-sweep")))
