# YADE side of the peer comparison (bench/peer/compare.py): the uniform 6 mm 3-D bed in YADE's
# HydroForceEngine with its own two-way coupled 1-D fluid (fluidResolution, the volume-averaged
# momentum balance with the Li & Sawamoto mixing length of Maurin et al. 2015), set up as the
# project's `fluid rans` wherever YADE's attributes allow. YADE runs this file inside its own
# Python (numpy and bench/peer/bed_rule.py, the project's bed rules, are all it imports besides
# yade):
#
#     yade -j 1 -n -x bench/peer/yade_rans.py SPEC.json
#
# SPEC.json (written by compare.py; every number is the project's own, in SI units):
#   mode       "deposit": settle a loose cloud in still water, write the bed (JSON) to "bed";
#              "transport": read "bed", drive the flow at "tau_star", write the q series to "out";
#              "check": read "bed", take one step in still water, write the contact and fluid
#              parameters YADE ended up with and each mobile grain's acceleration to "out";
#              "bed": read "bed" into a scene and write the scene's grains back to "out" as a
#              bed file (what YADE holds of a bed another code packed);
#              "column": read "bed", take "steps" fluid steps from rest at "tau_star" with the
#              grains held, write the solid fraction, eddy viscosity and velocity to "out"
#              ("past_end": the value left in phiPart one past its last cell, 0 by default)
#   bed file   length, width, d, d_bottom, frozen and mobile (centres), mobile_d and frozen_d
#              (each grain's diameter; without them d and d_bottom): bench/peer/beds.py
#   grain      d, n (mobile grains), length, width, d_bottom, n_x, n_y (the frozen lattice)
#   material   rho, s, c_m, mu, g, nu
#   contact    k_n, k_t, eta_n, eta_t (one mobile-mobile pair, N/m and N s/m), dt (YADE's step,
#              settings.YADE_DT_FACTOR of the project's)
#   deposit    seed, loose_fraction, ke_tolerance, check_time, max_time, damping
#   flow       tau_star, depth, grid (cell height / d), coupling_every (DEM steps per fluid
#              step), fluid_dt, spinup_fluid_dt, phi_max, kappa, hindrance, band, packed_fraction
#   run        spinup_time, run_time, sample_time; progress (file rewritten at every sample)
#
# How the project's model is mapped onto YADE's attributes (docs in compare.py and the README it
# writes):
# - added mass: YADE has none, so a grain gets the project's inertial density rho (s + C_M) and
#   the gravity g (s - 1)/(s + C_M - 1): YADE's weight minus its buoyancy rho V g' is then the
#   project's submerged weight (s - 1) rho V g, and the inertia is the project's.
# - contacts: ViscElMat with kn, ks, cn, cs given (YADE puts the two materials' values in
#   series, so each is twice the pair's); the frozen bottom's cn = cs = 0 leaves a mobile-frozen
#   pair with the mobile material's dashpot, twice a mobile pair's, as LAMMPS's mass-proportional
#   damping gives with m_eff = m. The time step is set (no GlobalStiffnessTimeStepper).
# - driving: dpdx = -rho u*^2 / depth with gravity[0] = 0, the project's G = u*^2 / depth on the
#   fluid and no streamwise body force on the grains (the project applies none).

import json
import math
import os
import sys
import time

import numpy as np
from yade import pack

sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))   # yade -x: argv[0] is this file
import bed_rule  # noqa: E402

spec = json.load(open(sys.argv[-1]))
mode = spec["mode"]
grain, material, contact = spec["grain"], spec["material"], spec["contact"]
D = grain["d"]
R = 0.5 * D
LENGTH, WIDTH = grain["length"], grain["width"]
VOLUME = math.pi / 6.0 * D ** 3
RHO, S, C_M, G = material["rho"], material["s"], material["c_m"], material["g"]
DENSITY = RHO * (S + C_M)                          # the project's inertial density
G_YADE = G * (S - 1.0) / (S + C_M - 1.0)           # weight - buoyancy = (s - 1) rho V g
G_SUB = G * (S - 1.0) / (S + C_M)                  # the project's settling measure g'
VISCO_DYN = RHO * material["nu"]
CELL_HEIGHT = 0.5                                  # m: periodic cell, far above the water


def write_json(path, data):
    """Written whole or not at all: a killed run leaves no half file."""
    tmp = path + ".tmp"
    with open(tmp, "w") as handle:
        json.dump(data, handle, indent=1)
    os.replace(tmp, path)


def materials():
    """(mobile, frozen) material ids: the project's pair constants in YADE's series rule."""
    friction = math.atan(material["mu"])
    mobile = O.materials.append(ViscElMat(
        kn=2.0 * contact["k_n"], ks=2.0 * contact["k_t"], cn=2.0 * contact["eta_n"],
        cs=2.0 * contact["eta_t"], frictionAngle=friction, density=DENSITY, label="mobile"))
    frozen = O.materials.append(ViscElMat(
        kn=2.0 * contact["k_n"], ks=2.0 * contact["k_t"], cn=0.0, cs=0.0,
        frictionAngle=friction, density=DENSITY, label="frozen"))
    return mobile, frozen


def frozen_lattice():
    """The project's frozen bottom: n_x x n_y touching grains resting on the floor z = 0."""
    d_b = grain["d_bottom"]
    return [((i + 0.5) * d_b, (j + 0.5) * d_b, 0.5 * d_b)
            for i in range(grain["n_x"]) for j in range(grain["n_y"])]


def new_scene(frozen_centres, mobile_centres, frozen_d=None, mobile_d=None):
    """The periodic scene: frozen spheres (diameter d_bottom, or frozen_d each), then the
    mobile ones (D, or mobile_d each); the mobile bodies' ids."""
    O.reset()
    O.periodic = True
    O.cell.setBox(LENGTH, WIDTH, CELL_HEIGHT)
    mobile_mat, frozen_mat = materials()
    frozen_d = frozen_d or [grain["d_bottom"]] * len(frozen_centres)
    mobile_d = mobile_d or [D] * len(mobile_centres)
    for c, d in zip(frozen_centres, frozen_d):
        O.bodies.append(sphere(c, 0.5 * d, fixed=True, material=frozen_mat))
    ids = [O.bodies.append(sphere(c, 0.5 * d, material=mobile_mat))
           for c, d in zip(mobile_centres, mobile_d)]
    O.dt = contact["dt"]
    return ids


def scene_bed(ids):
    """The scene's grains as a bed file: centres wrapped into the periodic cell, diameters."""
    mobile = set(ids)
    frozen = [b for b in O.bodies if b.id not in mobile]
    moving = [O.bodies[i] for i in ids]
    return {"length": LENGTH, "width": WIDTH, "d": D, "d_bottom": grain["d_bottom"],
            "frozen": [list(O.cell.wrap(b.state.pos)) for b in frozen],
            "mobile": [list(O.cell.wrap(b.state.pos)) for b in moving],
            "frozen_d": [2.0 * b.shape.radius for b in frozen],
            "mobile_d": [2.0 * b.shape.radius for b in moving],
            "dt": O.dt, "yade_version": yade.config.version}


def centres(ids):
    return np.array([tuple(O.bodies[i].state.pos) for i in ids])


def velocities(ids):
    return np.array([tuple(O.bodies[i].state.vel) for i in ids])


def engines(hydro, extra=(), damping=0.0):
    gravity = Vector3(0, 0, -G_YADE)
    O.engines = [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb()], allowBiggerThanPeriod=True),
        InteractionLoop([Ig2_Sphere_Sphere_ScGeom()], [Ip2_ViscElMat_ViscElMat_ViscElPhys()],
                        [Law2_ScGeom_ViscElPhys_Basic()]),
        hydro,
        *extra,
        NewtonIntegrator(damping=damping, gravity=gravity, label="newton"),
    ]


def hydro_engine(ids, z_ref, n_cell, dz, flow):
    """HydroForceEngine with the project's settings; the fluid at rest until driven."""
    hydro = HydroForceEngine(
        densFluid=RHO, viscoDyn=VISCO_DYN, zRef=z_ref, gravity=Vector3(0, 0, -G_YADE),
        deltaZ=dz, nCell=n_cell, vCell=LENGTH * WIDTH * dz, radiusPart=R, ids=list(ids),
        expoRZ=flow.get("hindrance", 0.0), lift=False, phiMax=flow.get("phi_max", 0.6),
        kappa=flow.get("kappa", 0.4), ilm=2, iturbu=1, iusl=1, irheolf=0, viscousSubLayer=0,
        velFluct=False, steadyFlow=True, dpdx=0.0, label="hydro")
    return hydro


def fluid_grid(z, flow):
    """The project's grid on this bed (bed_rule.fluid_grid); YADE's fluid spans nCell - 1
    cells (its last cell lies above the surface)."""
    grid = bed_rule.fluid_grid(z, R, LENGTH * WIDTH, flow)
    grid["n_cell"] = grid["cells"] + 1
    return grid


def check_packed(hydro, phi_max):
    """Li & Sawamoto's mixing length in fluidResolution searches down for a cell at phiMax and
    reads out of bounds if there is none: stop with the reason instead."""
    phi = np.array(hydro.phiPart)
    if phi.max() < phi_max:
        raise SystemExit(f"no fluid cell reaches phi_max {phi_max} (densest {phi.max():.3f}): "
                         "YADE's mixing length needs a packed cell")


def initialise(hydro, n_cell, past_end=0.0):
    """initialization(), then phiPart as n_cell + 1 zeros. fluidResolution's Li & Sawamoto
    search for the highest packed cell (ilm = 2) starts at phiPart[nCell], one past the last
    cell: with an even nCell that slot is the allocation's padding, stale heap data, and a stale
    value >= phiMax counts the whole column as packed bed (no eddy viscosity anywhere, the fluid
    accelerating freely; seen on a bed of 176 cells). averageProfile() copies nCell values into
    phiPart, which keeps its buffer: the slot past the end stays 0 (`past_end`: the column mode
    sets another value, to show what a stale one does)."""
    hydro.initialization()
    hydro.phiPart = [0.0] * n_cell + [past_end]


def check_turbulent(hydro):
    """The spun-up column has an eddy viscosity somewhere (see initialise)."""
    if not max(hydro.turbulentViscosity) > 0.0:
        raise SystemExit("YADE's eddy viscosity is zero over the whole column after the spin-up: "
                         "its mixing length took every cell as packed bed")


def resolve(hydro, duration, dt_fluid):
    """fluidResolution over `duration` in whole steps of dt_fluid (its loop runs while the
    elapsed time is below the end, so the end is set half a step short)."""
    steps = max(1, int(round(duration / dt_fluid)))
    hydro.fluidResolution((steps - 0.5) * duration / steps, duration / steps)


def spin_up_fluid(hydro, flow, max_time=200.0, chunk=0.01, every=1.0, tolerance=1e-5):
    """The profile over the bed as it is, grains held (the project's fix converges its spin-up
    the same way, to a steady residual of 1e-6). fluidResolution keeps the drag coefficients
    of its start, so the drag is refreshed (averageProfile) every `chunk` of fluid time; the
    profile is steady when it changes by less than `tolerance` of its maximum over `every`."""
    elapsed, change = 0.0, float("inf")
    chunks = int(round(every / chunk))
    while elapsed < max_time and change >= tolerance:
        before = np.array(hydro.vxFluid)
        for _ in range(chunks):
            hydro.averageProfile()
            check_packed(hydro, flow["phi_max"])
            resolve(hydro, chunk, flow["spinup_fluid_dt"])
        elapsed += every
        after = np.array(hydro.vxFluid)
        change = float(np.abs(after - before).max() / max(np.abs(after).max(), 1e-12))
    return {"fluid_time": elapsed, "relative_change_last_s": change,
            "converged": change < tolerance}


def deposit():
    """YADE's own deposition: a loose periodic cloud over the frozen lattice settles in still
    water (HydroForceEngine: buoyancy and drag, Newton's numerical damping as in YADE's
    sediment-transport example) until every grain's v^2 / (2 g' d) is under ke_tolerance."""
    dep = spec["deposit"]
    frozen = frozen_lattice()
    loose_height = grain["n"] * VOLUME / (dep["loose_fraction"] * LENGTH * WIDTH)
    cloud = pack.SpherePack()
    bottom = grain["d_bottom"]
    cloud.makeCloud(minCorner=(0, 0, bottom), maxCorner=(LENGTH, WIDTH, bottom + loose_height),
                    rMean=R, rRelFuzz=0.0, num=grain["n"], periodic=True, seed=dep["seed"])
    placed = [tuple(c) for c, _ in cloud]
    if len(placed) != grain["n"]:
        raise SystemExit(f"makeCloud placed {len(placed)} of {grain['n']} grains: lower "
                         "deposit.loose_fraction")
    ids = new_scene(frozen, placed)
    z = centres(ids)[:, 2]
    dz = 0.25 * D
    n_cell = int(math.ceil((z.max() + D) / dz)) + 1
    hydro = hydro_engine(ids, 0.0, n_cell, dz, {"hindrance": 0.0})
    engines(hydro, damping=dep["damping"])
    hydro.initialization()          # zero fluid velocity, zero phi (no hindrance): still water
    started = time.perf_counter()
    check_steps = max(1, int(round(dep["check_time"] / O.dt)))
    ratio = float("inf")
    while O.time < dep["max_time"]:
        O.run(check_steps, True)
        v = velocities(ids)
        ratio = float(((v ** 2).sum(axis=1) / (2.0 * G_SUB * D)).max())
        if ratio < dep["ke_tolerance"]:
            break
    if ratio >= dep["ke_tolerance"]:
        fastest = int(np.argmax((v ** 2).sum(axis=1)))
        raise SystemExit(f"bed not settled after {O.time:.3g} s: max v^2/(2 g' d) = {ratio:.3g} "
                         f"(grain at z = {centres(ids)[fastest, 2]:.4g} m, v = {v[fastest]})")
    bed = scene_bed(ids)
    bed.update(settle_time=O.time, settle_wall_s=time.perf_counter() - started,
               ke_ratio_max=ratio, seed=dep["seed"], ke_tolerance=dep["ke_tolerance"])
    write_json(spec["bed"], bed)


def load_bed():
    bed = json.load(open(spec["bed"]))
    if len(bed["mobile"]) != grain["n"]:
        raise SystemExit(f"{spec['bed']}: {len(bed['mobile'])} mobile grains, the spec says "
                         f"{grain['n']}")
    return bed, new_scene([tuple(c) for c in bed["frozen"]], [tuple(c) for c in bed["mobile"]],
                          bed.get("frozen_d"), bed.get("mobile_d"))


def transport_rate(ids):
    """q = sum V v_x / (L W) over the mobile grains, m^2/s (the project's 3-D definition)."""
    return VOLUME * float(velocities(ids)[:, 0].sum()) / (LENGTH * WIDTH)


def transport():
    flow, run = spec["flow"], spec["run"]
    bed, ids = load_bed()
    grid = fluid_grid(centres(ids)[:, 2], flow)
    hydro = hydro_engine(ids, grid["z_ref"], grid["n_cell"], grid["dz"], flow)
    ustar = math.sqrt(flow["tau_star"] * (S - 1.0) * G * D)
    period = flow["coupling_every"] * O.dt
    sample_steps = max(1, int(round(run["sample_time"] / O.dt)))
    total_steps = int(round((run["spinup_time"] + run["run_time"]) / O.dt))
    series = {"step": [], "time": [], "q": [], "z_max": []}
    mean_profile = {"n": 0, "u": np.zeros(grid["n_cell"] + 1), "phi": np.zeros(grid["n_cell"])}
    started = [time.perf_counter()]

    def couple():
        hydro.averageProfile()
        check_packed(hydro, flow["phi_max"])
        resolve(hydro, period, flow["fluid_dt"])

    def sample():
        series["step"].append(O.iter)
        series["time"].append(O.time)
        series["q"].append(transport_rate(ids))
        series["z_max"].append(float(centres(ids)[:, 2].max()))
        if O.time >= run["spinup_time"] - 0.5 * O.dt:
            mean_profile["n"] += 1
            mean_profile["u"] += np.array(hydro.vxFluid)
            mean_profile["phi"] += np.array(hydro.phiPart)
        write_json(run["progress"], {"time": O.time, "end": total_steps * O.dt,
                                     "wall_s": time.perf_counter() - started[0]})

    globals().update(couple=couple, sample=sample)
    engines(hydro, extra=[PyRunner(iterPeriod=flow["coupling_every"], command="couple()"),
                          PyRunner(iterPeriod=sample_steps, command="sample()")])
    initialise(hydro, grid["n_cell"])
    hydro.dpdx = -RHO * ustar ** 2 / flow["depth"]
    spun = spin_up_fluid(hydro, flow)
    check_turbulent(hydro)
    spun["eddy_viscosity_max"] = max(hydro.turbulentViscosity)
    hydro.averageProfile()
    sample()                        # the frame at t = 0, as the project's dump has its first
    started[0] = time.perf_counter()
    cpu0 = time.process_time()
    O.run(total_steps, True)
    wall, cpu = time.perf_counter() - started[0], time.process_time() - cpu0
    n = max(mean_profile["n"], 1)
    write_json(spec["out"], {
        "engine": "yade", "yade_version": yade.config.version, "tau_star": flow["tau_star"],
        "ustar": ustar, "dt": O.dt, "steps": total_steps, "sim_s": total_steps * O.dt,
        "wall_s": wall, "cpu_s": cpu, "sim_s_per_wall_s": total_steps * O.dt / wall,
        "grid": grid, "fluid_spinup": spun, "fluid_period": period,
        "series": series, "spinup_time": run["spinup_time"], "run_time": run["run_time"],
        "window_profile": {"z": (grid["z_ref"] + (np.arange(grid["n_cell"]) + 0.5)
                                 * grid["dz"]).tolist(),
                           "u_fluid": (mean_profile["u"][1:] / n).tolist(),
                           "phi": (mean_profile["phi"] / n).tolist(), "samples": mean_profile["n"]},
        "bed": {"file": spec["bed"], "settle_time": bed.get("settle_time")}})


def check():
    """One step in still water: what YADE made of the numbers it was given."""
    flow = spec["flow"]
    _, ids = load_bed()
    grid = fluid_grid(centres(ids)[:, 2], flow)
    hydro = hydro_engine(ids, grid["z_ref"], grid["n_cell"], grid["dz"], flow)
    engines(hydro)
    initialise(hydro, grid["n_cell"])
    O.run(1, True)
    frozen = {b.id for b in O.bodies if not b.dynamic}
    pairs = []
    for i in O.interactions:
        if i.isReal:
            pairs.append({"frozen": len({i.id1, i.id2} & frozen), "kn": i.phys.kn,
                          "ks": i.phys.ks, "cn": i.phys.cn, "cs": i.phys.cs,
                          "tan_friction": i.phys.tangensOfFrictionAngle})
    write_json(spec["out"], {
        "pairs": pairs, "dt": O.dt, "grid": grid,
        "mass": [O.bodies[i].state.mass for i in ids],
        "inertia": [O.bodies[i].state.inertia[0] for i in ids],
        "acceleration": [list(O.bodies[i].state.vel / O.dt) for i in ids]})


def column():
    """The fluid over the bed held still: the profiles after `steps` fluid steps from rest at
    tau_star (what the spin-up starts from)."""
    flow = spec["flow"]
    _, ids = load_bed()
    grid = fluid_grid(centres(ids)[:, 2], flow)
    hydro = hydro_engine(ids, grid["z_ref"], grid["n_cell"], grid["dz"], flow)
    engines(hydro)
    initialise(hydro, grid["n_cell"], spec.get("past_end", 0.0))
    hydro.dpdx = -RHO * math.sqrt(flow["tau_star"] * (S - 1.0) * G * D) ** 2 / flow["depth"]
    hydro.averageProfile()
    check_packed(hydro, flow["phi_max"])
    for _ in range(spec["steps"]):
        resolve(hydro, flow["fluid_dt"], flow["fluid_dt"])
    write_json(spec["out"], {"grid": grid, "phi": list(hydro.phiPart),
                             "eddy_viscosity": list(hydro.turbulentViscosity),
                             "u": list(hydro.vxFluid)})


def bed_back():
    """The bed file as YADE holds it once read into a scene."""
    _, ids = load_bed()
    write_json(spec["out"], scene_bed(ids))


{"deposit": deposit, "transport": transport, "check": check, "bed": bed_back,
 "column": column}[mode]()
