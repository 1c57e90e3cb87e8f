"""One bed for both codes of the peer comparison.

A project pack directory's bed.data (every grain's centre and diameter, the frozen bottom with
its own) becomes the bed.json that bench/peer/yade_rans.py reads, and a bed.json (YADE's
deposition, or one exported here) becomes a project pack directory: bed.data in the box the
config gives and a finished pack.json (mbs.io.records.PackRecord), which `mbs run --bed DIR` and
`mbs sweep --bed DIR` accept.

bed.json: length, width (m, the periodic box), d, d_bottom (m), frozen and mobile (centres,
[x, y, z] each, m), and where given mobile_d and frozen_d (each grain's diameter; a bed without
them has the diameters d and d_bottom), settle_time, settle_wall_s, ke_ratio_max, dt, seed,
yade_version (YADE's deposition) or source (the pack directory it was exported from).

    .venv/bin/python bench/peer/beds.py export PACK_DIR bed.json
    .venv/bin/python bench/peer/beds.py import bed.json CONFIG.toml PACK_DIR [--set KEY=VALUE ...]

Exit codes: 0 done, 2 bad input (a file or a bed that does not fit the config: nothing written).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from mbs.io.datafile import data_box, read_data_atoms, write_data
from mbs.io.records import PackRecord, read_pack, write_record
from mbs.io.rundir import PackDir, Status
from mbs.workflow import config as cfg
from mbs.workflow import packing, sorting
from mbs.workflow.bed.box import resolve
from mbs.workflow.bed.check import BedMismatchError, check_bed

# a diameter of the file is a class's when within this relative distance (the files print 17
# significant digits)
DIAMETER_RTOL = 1e-9


class BedError(ValueError):
    """A bed file or pack directory that cannot be carried over; the message names it."""


def _pack_config(pack_dir: Path) -> dict:
    record = read_pack(pack_dir)
    if record is None or not isinstance(record.config, dict):
        raise BedError(f"{PackDir(pack_dir).record}: missing or not a pack record")
    return record.config


def export_bed(pack_dir: Path, out: Path, config: dict | None = None) -> dict:
    """The 3-D packed bed of pack_dir (its config: `config`, else its pack.json's) as bed.json
    at `out`; the bed written."""
    pack_dir = Path(pack_dir)
    config = config or _pack_config(pack_dir)
    if config["domain"]["dimension"] != 3:
        raise BedError(f"{pack_dir}: a 2-D bed; YADE's side of the comparison is 3-D")
    path = PackDir(pack_dir).bed
    try:
        atoms = read_data_atoms(path)
        extents = data_box(path)
    except (OSError, ValueError, IndexError) as exc:
        raise BedError(f"{path}: unreadable ({exc})") from None
    bottom_type = cfg.bottom_type(config)
    mobile, frozen = atoms[atoms["type"] < bottom_type], atoms[atoms["type"] == bottom_type]
    if len(mobile) + len(frozen) != len(atoms):
        raise BedError(f"{path}: atom types above the bottom's {bottom_type}")
    classes = config["bed"]["classes"]
    bed = {"length": extents["x"], "width": extents["y"], "d": classes[-1]["d"],
           "d_bottom": cfg.bottom_diameter(config),
           "frozen": _centres(frozen), "mobile": _centres(mobile),
           "frozen_d": frozen["diameter"].tolist(), "mobile_d": mobile["diameter"].tolist(),
           "source": str(pack_dir.resolve())}
    record = read_pack(pack_dir)
    if record is not None:
        bed.update(settle_time=record.get("settle_time"), dt=record.get("dt"),
                   seed=record.get("seed"), ke_ratio_max=record.get("ke_ratio_max"))
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    Path(out).write_text(json.dumps(bed, indent=1))
    return bed


def _centres(atoms: np.ndarray) -> list[list[float]]:
    return np.column_stack([atoms["x"], atoms["y"], atoms["z"]]).tolist()


def read_bed(path: Path) -> dict:
    """bed.json with its grains as arrays: mobile and frozen (n x 3), mobile_d and frozen_d."""
    try:
        bed = json.loads(Path(path).read_text())
        out = dict(bed)
        for kind, default in (("mobile", "d"), ("frozen", "d_bottom")):
            centres = np.array(bed[kind], dtype=float).reshape(-1, 3)
            out[kind] = centres
            out[f"{kind}_d"] = np.array(bed.get(f"{kind}_d", [bed[default]] * len(centres)),
                                        dtype=float)
            if out[f"{kind}_d"].shape != (len(centres),):
                raise ValueError(f"{kind}_d: {out[f'{kind}_d'].size} diameters for "
                                 f"{len(centres)} grains")
        float(bed["length"]), float(bed["width"])
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise BedError(f"{path}: not a bed file ({type(exc).__name__}: {exc})") from None
    return out


def _types(path: Path, diameters: np.ndarray, classes: list[dict]) -> np.ndarray:
    """Each mobile grain's atom type: the class of its diameter."""
    known = np.array([c["d"] for c in classes])
    match = np.isclose(diameters[:, None], known[None, :], rtol=DIAMETER_RTOL, atol=0.0)
    lost = np.nonzero(~match.any(axis=1))[0]
    if len(lost):
        raise BedError(f"{path}: mobile grain {lost[0]} has d = {diameters[lost[0]]:.6g} m, no "
                       f"class of the config has it ({', '.join(f'{d:.6g}' for d in known)})")
    return match.argmax(axis=1) + 1


def _problems(path: Path, bed: dict, config: dict, resolved, types: np.ndarray) -> list[str]:
    """What keeps the bed out of the config's box and classes (check_bed's rules, before
    anything is written)."""
    geom, problems = resolved.box, []
    for key in ("length", "width"):
        if not math.isclose(float(bed[key]), geom[key], rel_tol=1e-9):
            problems.append(f"{key} {bed[key]} m, the config has {geom[key]} m")
    for c in resolved.classes:
        if (n := int(np.sum(types == c.type))) != c.n:
            problems.append(f"class {c.type}: {n} grains, the config has {c.n}")
    bottom = geom["bottom"]
    if len(bed["frozen"]) != bottom["n"]:
        problems.append(f"the bottom layer: {len(bed['frozen'])} grains, the config has "
                        f"{bottom['n']}")
    if len(bed["frozen_d"]) and not np.allclose(bed["frozen_d"], bottom["d"], rtol=DIAMETER_RTOL,
                                                atol=0.0):
        problems.append(f"the bottom layer: d = {bed['frozen_d'].min():.6g}..."
                        f"{bed['frozen_d'].max():.6g} m, the config has {bottom['d']:.6g} m")
    z = np.concatenate([bed["mobile"][:, 2], bed["frozen"][:, 2]])
    if len(z) and not (z.min() > 0.0 and z.max() < geom["top"]):
        problems.append(f"centres at z = {z.min():.6g}..{z.max():.6g} m, outside the config's "
                        f"box (0, {geom['top']:.6g}) m")
    return problems


def import_bed(path: Path, config: dict, pack_dir: Path, config_file: str = "") -> PackRecord:
    """bed.json at `path` as a finished pack directory of `config` (a 3-D config whose classes
    and bottom the bed holds): bed.data in the config's box (centres wrapped into the periodic
    box), bed.png and pack.json. Refused, with nothing written, when the bed does not fit."""
    path, pack_dir = Path(path), Path(pack_dir)
    if config["domain"]["dimension"] != 3:
        raise BedError(f"{config_file or '<config>'}: a 2-D config; bed files are 3-D")
    bed = read_bed(path)
    resolved = resolve(config, config_file or "<config>")
    types = _types(path, bed["mobile_d"], config["bed"]["classes"])
    problems = _problems(path, bed, config, resolved, types)
    if problems:
        raise BedError(f"{path}: not a bed of this config: " + "; ".join(problems))
    pack = PackDir(pack_dir)
    if pack.record.exists() or pack.bed.exists():
        raise BedError(f"{pack_dir}: holds a bed already; choose a fresh directory")
    period = np.array([resolved.box["length"], resolved.box["width"], math.inf])
    mobile = np.where(np.isfinite(period), np.mod(bed["mobile"], period), bed["mobile"])
    frozen = np.where(np.isfinite(period), np.mod(bed["frozen"], period), bed["frozen"])
    pack_dir.mkdir(parents=True, exist_ok=True)
    version = bed.get("yade_version")
    origin = f"deposited by YADE {version}" if version else f"from {bed.get('source', 'elsewhere')}"
    write_data(pack.bed, resolved, types, mobile, frozen,
               title=f"mbs bed '{resolved.bed.name}' imported from {path.name}, {origin}")
    try:
        check_bed(config, pack_dir, where=str(path))
    except BedMismatchError as exc:        # _problems missed it: leave nothing behind
        pack.bed.unlink()
        raise BedError(str(exc)) from None
    atoms = read_data_atoms(pack.bed)
    shares = sorting.bed_shares(config, atoms)
    settle_time = bed.get("settle_time")
    packing.plot_bed(config, atoms, pack.picture,
                     f"bed '{resolved.bed.name}' imported from {path.name}, {origin}", shares)
    # the data file is LAMMPS's (engine "lammps"); who settled the bed is in `extra`; numbers
    # the source does not give are left out of pack.json rather than written as null
    given = {"seed": bed.get("seed"), "wall_time": bed.get("settle_wall_s"),
             "ke_ratio_max": bed.get("ke_ratio_max"), "settle_time": settle_time}
    record = PackRecord(
        status=Status.FINISHED, error=None, dt=bed.get("dt") or resolved.dt,
        ke_tolerance=resolved.packing.ke_tolerance, geometry=resolved.box,
        data_file=PackDir.BED, picture=PackDir.PICTURE, engine="lammps", config=config,
        config_file=config_file,
        bed=packing.bed_statistics(config, atoms), surface_shares=shares,
        **{k: v for k, v in given.items() if v is not None},
        extra={"imported_from": str(path.resolve()), "settled_by": "yade" if version else
               "another code", "yade_version": bed.get("yade_version"),
               "source": bed.get("source")})
    write_record(pack.record, record)
    return record


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    out = sub.add_parser("export", help="a pack directory's bed as bed.json")
    out.add_argument("pack_dir", type=Path)
    out.add_argument("bed_json", type=Path)
    into = sub.add_parser("import", help="bed.json as a pack directory of a config")
    into.add_argument("bed_json", type=Path)
    into.add_argument("config", type=Path)
    into.add_argument("pack_dir", type=Path)
    into.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    args = parser.parse_args(argv)
    try:
        if args.command == "export":
            bed = export_bed(args.pack_dir, args.bed_json)
            print(f"beds.py: {len(bed['mobile'])} mobile and {len(bed['frozen'])} frozen grains "
                  f"-> {args.bed_json}")
        else:
            config = cfg.load(args.config, args.set)
            import_bed(args.bed_json, config, args.pack_dir, str(args.config))
            print(f"beds.py: {args.bed_json} -> {args.pack_dir}")
    except (BedError, cfg.ConfigError) as exc:
        print(f"beds.py: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
