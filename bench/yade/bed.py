# YADE side of bench/yade_compare.py: the uniform 6 mm 3-D bed of bench/configs/uniform_6mm_3d.toml
# built in YADE, driven by HydroForceEngine with an imposed log-law profile, timed in transport.
#
#     yade -j 1 -n -x bench/yade/bed.py SPEC.json
#
# SPEC.json: {"tiles": 1 or 2, "steps": timed steps, "spinup_time": s, "tau_star": Shields number,
#             "cache": folder for the deposited bed, "out": result JSON}
# The contact law and time step are YADE's own recipe for this engine (its HydroForceEngine
# sediment-transport example): ViscElMat with the stiffness of the rigid-grain limit
# (k_n = 1e4 p_max d), restitution 0.5, GlobalStiffnessTimeStepper at 0.7; the bed (grain size,
# box, depth, frozen bottom layer, friction, density) and the forcing (log law at tau*, buoyant
# weight, quadratic drag) are the project's. YADE runs this file inside its own Python: it may use
# only what YADE ships.

import json
import math
import os
import sys
import time

import numpy as np
from yade import pack

spec = json.load(open(sys.argv[-1]))
tiles = int(spec["tiles"])

D = 6.0e-3                      # m, grain diameter
S = 2.65                        # specific gravity (quartz), as the project
RHO = 1000.0                    # kg/m^3, water
MU = 0.577                      # Coulomb friction, as the project (tan 30 deg)
G = 9.81
KARMAN, AR = 0.4, 8.5           # log law, as the project
CELLS = 10 * tiles              # the box is CELLS x CELLS diameters, one frozen sphere per cell
MOBILE = 1165 * tiles * tiles   # mobile grains, as the project's bed
LAYERS = 10.0                   # bed depth in diameters (sets YADE's stiffness recipe)
PHI_MAX = 0.61

length = width = CELLS * D
height = 0.4                    # m: room for the bed and for saltating grains
z_bottom = 2.0 * D
N_CELL = 400                    # fluid profile cells over the height
dz = height / N_CELL

p_max = (S - 1.0) * RHO * PHI_MAX * LAYERS * D * G
k_n = 1e4 * p_max * D           # rigid-grain limit
O.materials.append(ViscElMat(en=0.5, et=0.0, young=k_n / D, poisson=0.5, density=S * RHO,
                             frictionAngle=math.atan(MU), label="grain"))

O.periodic = True
O.cell.setBox(length, width, height)


def build():
    for i in range(CELLS):
        for j in range(CELLS):
            O.bodies.append(sphere(((i + 0.5) * D, (j + 0.5) * D, z_bottom), D / 2, fixed=True,
                                   material="grain"))
    cloud = pack.SpherePack()
    # loose cloud at ~0.15 solid fraction above the bottom (denser: makeCloud finds no room)
    top = z_bottom + D + MOBILE * math.pi / 6 * D ** 3 / (0.15 * length * width)
    cloud.makeCloud(minCorner=(0, 0, z_bottom + D), maxCorner=(length, width, top),
                    rMean=D / 2, rRelFuzz=0.0, num=MOBILE, seed=13)
    cloud.toSimulation(material="grain")


def replicate(tile_file):
    """The bed as tiles x tiles copies of the deposited 10 d x 10 d bed (as the project builds
    its large beds): depositing 4 660 spheres would take longer than the whole comparison."""
    O.load(tile_file)
    tile = [(b.state.pos, b.state.vel, b.dynamic) for b in O.bodies]
    O.resetThisScene()
    O.periodic = True
    O.cell.setBox(length, width, height)
    O.materials.append(ViscElMat(en=0.5, et=0.0, young=k_n / D, poisson=0.5, density=S * RHO,
                                 frictionAngle=math.atan(MU), label="grain"))
    for i in range(tiles):
        for j in range(tiles):
            for pos, vel, dynamic in tile:
                b = sphere(pos + Vector3(i * length / tiles, j * width / tiles, 0), D / 2,
                           fixed=not dynamic, material="grain")
                b.state.vel = vel
                O.bodies.append(b)


def cache_file(cells):
    return os.path.join(spec["cache"], f"yade-uniform6mm-{cells}x{cells}.yade.gz")


cached = cache_file(CELLS)
if os.path.exists(cached):
    O.load(cached)
elif tiles > 1 and os.path.exists(cache_file(10)):
    replicate(cache_file(10))
    os.makedirs(spec["cache"], exist_ok=True)
    O.save(cached)
else:
    build()
mobile_ids = [b.id for b in O.bodies if b.dynamic]
if len(mobile_ids) != MOBILE:
    raise SystemExit(f"{len(mobile_ids)} mobile spheres, expected {MOBILE} (makeCloud found no room?)")

gravity = Vector3(0, 0, -G)
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb()], allowBiggerThanPeriod=True),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom()], [Ip2_ViscElMat_ViscElMat_ViscElPhys()],
                    [Law2_ScGeom_ViscElPhys_Basic()]),
    HydroForceEngine(densFluid=RHO, viscoDyn=1e-3, zRef=0.0, gravity=gravity, deltaZ=dz,
                     expoRZ=3.1, nCell=N_CELL, vCell=length * width * dz, ids=mobile_ids,
                     label="hydro", dead=True),
    GlobalStiffnessTimeStepper(defaultDt=1e-5, viscEl=True, timestepSafetyCoefficient=0.7,
                               label="stepper"),
    NewtonIntegrator(damping=0.2, gravity=gravity, label="newton"),
]

if not os.path.exists(cached):
    # deposit in still fluid (numerical damping on), then rest: not timed, cached
    O.run(1, True)
    while O.time < 0.6:
        O.run(500, True)
    os.makedirs(spec["cache"], exist_ok=True)
    O.save(cached)


def bed_top():
    """Mean height of the 10 % highest grain centres (the bed surface for the log law)."""
    z = np.sort([O.bodies[i].state.pos[2] for i in mobile_ids])
    return float(np.mean(z[-len(z) // 10:]))


def log_law(ustar, z_top):
    """The project's log law u = u* (ln(z/k_s)/kappa + A_r), k_s = d, z from one d below the
    surface; zero inside the bed (linear over the last d)."""
    u = np.zeros(N_CELL)
    for k in range(N_CELL):
        zeta = k * dz - (z_top - D)
        if zeta >= D:
            u[k] = ustar * (math.log(zeta / D) / KARMAN + AR)
        elif zeta > 0:
            u[k] = ustar * AR * zeta / D
    return u


ustar = math.sqrt(spec["tau_star"] * (S - 1.0) * G * D)
hydro.initialization()           # sizes the fluid and fluctuation vectors (else it segfaults)
hydro.vxFluid = log_law(ustar, bed_top())
hydro.ReynoldStresses = np.zeros(N_CELL)
hydro.turbulentFluctuation()     # zero fluctuations: the imposed mean profile only
hydro.dead = False
newton.damping = 0.0

start_time = O.time
while O.time - start_time < spec["spinup_time"]:
    O.run(200, True)

# the timed window: transport only; the stepper keeps running as in YADE's own example
steps = int(spec["steps"])
t0_sim, t0, cpu0 = O.time, time.perf_counter(), time.process_time()
O.run(steps, True)
wall, cpu = time.perf_counter() - t0, time.process_time() - cpu0
sim = O.time - t0_sim

mobile = set(mobile_ids)
contacts = sum((i.id1 in mobile) + (i.id2 in mobile) for i in O.interactions if i.isReal)
speeds = [O.bodies[i].state.vel[0] for i in mobile_ids]
result = {"engine": "yade", "version": yade.config.version,
          "grains": len(O.bodies), "mobile": len(mobile_ids), "steps": steps, "dt": O.dt,
          "wall_s": wall, "cpu_s": cpu, "sim_s": sim, "particle_steps_per_s": len(O.bodies) * steps / wall,
          "sim_s_per_wall_s": sim / wall, "contacts_per_grain": contacts / len(mobile_ids),
          "k_n": k_n / 2, "mean_vx": float(np.mean(speeds)), "ustar": ustar}
json.dump(result, open(spec["out"], "w"), indent=1)
