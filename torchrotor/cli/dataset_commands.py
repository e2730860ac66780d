"""`torchrotor generate` and `torchrotor dataset info`; `register(subparsers)` adds them to the
torchrotor parser."""

from __future__ import annotations

from ..arguments import positive_int, print_json
from .common import needs_extra


def _generate(args) -> int:
    with needs_extra("datasets", "generate"):
        from ..dataset import generate

    manifest = generate(
        args.space,
        args.samples,
        args.out,
        shard_size=args.shard_size,
        scheduler=args.scheduler,
        workers=args.workers,
        progress=not args.no_progress,
        seed=args.seed,
    )
    rows = sum(s["rows"] for s in manifest["shards"])
    failed = sum(s["failed_rows"] for s in manifest["shards"])
    if args.json:
        print_json(
            {
                "directory": str(args.out),
                "rows": rows,
                "samples": manifest["n_samples"],
                "speeds_rpm": manifest["speeds_rpm"],
                "shards": len(manifest["shards"]),
                "failed_rows": failed,
            }
        )
        return 0
    print(
        f"{args.out}: {rows} rows ({manifest['n_samples']} geometries x {len(manifest['speeds_rpm'])} speeds)"
        f" in {len(manifest['shards'])} shards, {failed} failed rows"
    )
    return 0


def _solved_as(cutoff_hz) -> str:
    """How the rows were solved, from the manifest's outputs.cutoff_hz (solve's cutoff_hz)."""
    if cutoff_hz is None:
        return "rows solved on the full basis"
    if cutoff_hz == "ceiling":
        return "rows solved on its reduction at each rotor's frequency ceiling"
    return f"rows solved on its reduction at {cutoff_hz:g} Hz"


def format_info(report: dict) -> str:
    """`dataset info` as text."""
    lines = [
        f"{report['directory']}: {'complete' if report['complete'] else 'INCOMPLETE'}",
        f"rows      {report['rows']} of {report['expected_rows']}",
        f"shards    {report['shards']} of {report['expected_shards']}",
        f"samples   {report['samples']} ({report['sampling']}, seed {report['seed']})",
        f"basis     {report['basis_label']}; {_solved_as(report['cutoff_hz'])}; {report['modes']} modes per row",
    ]
    for kind in ("missing", "corrupt"):
        if report[f"{kind}_shards"]:
            lines.append(f"{kind:9} shards {', '.join(map(str, report[f'{kind}_shards']))}")
    speed = report["speed"]
    each = (
        f"one drawn in each of {speed['count']} equal cells per shard (stratified)"
        if speed["spacing"] == "stratified"
        else f"a grid of {speed['count']} in every shard"
    )
    lines.append(
        f"speed     {speed['rpm_low']:g} .. {speed['rpm_high']:g} rpm, {speed['count']} speeds per geometry, {each};"
        f" {speed['distinct']} distinct speeds in the rows"
    )
    lines.append("parameter ranges (declared; observed in the rows present):")
    width = max(len(p["name"]) for p in report["parameters"])
    for p in report["parameters"]:
        lo, hi = p["observed"]
        seen = "-" if lo is None else f"{lo:.6g} .. {hi:.6g}"
        lines.append(
            f"  {p['name']:{width}}  {p['low']:.6g} .. {p['high']:.6g} {p['distribution']:11}  {seen}"
            f"   {', '.join(p['paths'])}"
        )
    lines.append(f"failed rows {report['failed_rows']}")
    for f in report["failures"]:
        samples = ", ".join(map(str, f["samples"][:10])) + (", ..." if len(f["samples"]) > 10 else "")
        lines.append(f"  {f['rows']} rows, samples {samples}: {f['status']}")
    return "\n".join(lines)


def _info(args) -> int:
    with needs_extra("datasets", "dataset info"):
        from ..dataset import info

    report = info(args.dir, verify=args.verify)
    if args.json:
        print_json(report)
    else:
        print(format_info(report))
    return 0


def register(subparsers) -> None:
    """Add `generate` and `dataset info` to an argparse subparsers object."""
    g = subparsers.add_parser(
        "generate",
        help="generate a dataset of natural frequencies over a design space",
        description="Sample a design space, solve every geometry at every speed and write "
        "Parquet shards plus _manifest.json; rerun the same command to resume.",
    )
    g.add_argument("space", help="design-space file (TOML), e.g. data/design_spaces/turbine_generator.toml")
    g.add_argument("--samples", type=positive_int, required=True, help="number of geometries (rows = samples x speeds)")
    g.add_argument("--out", required=True, help="output directory (created; an earlier run there is resumed)")
    g.add_argument("--shard-size", type=positive_int, default=64, help="geometries per shard file (default 64)")
    g.add_argument(
        "--scheduler",
        help="Dask distributed scheduler address, e.g. tcp://host:8786 (workers write to --out, so it must be shared)",
    )
    g.add_argument(
        "--workers",
        type=positive_int,
        default=1,
        help="local processes of one thread each, solving shards side by side (default 1; 2 on 2 cores is ~2x)",
    )
    g.add_argument("--seed", type=int, help="sampling seed (default: the file's [sampling] seed)")
    g.add_argument("--no-progress", action="store_true", help="no progress bar")
    g.add_argument("--json", action="store_true", help="machine-readable summary")
    g.set_defaults(run=_generate)

    d = subparsers.add_parser("dataset", help="inspect a generated dataset")
    dsub = d.add_subparsers(dest="dataset_command", required=True)
    i = dsub.add_parser("info", help="rows, shards, ranges, missing shards and failed rows of a dataset")
    i.add_argument("dir", help="dataset directory")
    i.add_argument("--verify", action="store_true", help="recompute every shard's checksum")
    i.add_argument("--json", action="store_true", help="machine-readable output")
    i.set_defaults(run=_info)
