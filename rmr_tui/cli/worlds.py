"""`rmr-tui world generate`: sets of arenas for practice and evaluation (``sims.generate``)."""

from __future__ import annotations

from pathlib import Path

import typer

from rmr_tui.cli.app import app
from rmr_tui.cli.options import BadInput, parse_point
from sims.generate.spec import (
    DEFAULT_MIN_PASSAGE_M,
    DEFAULT_MISSING,
    DEFAULT_PAIRS,
    DEFAULT_SIZE_M,
    MAX_COUNT,
    MAX_MISSING,
    MAX_PAIRS,
    MIN_PASSAGE_HIGH_M,
    MIN_PASSAGE_LOW_M,
)

__all__ = ["world_app"]

world_app = typer.Typer(help="Generate worlds to practise and evaluate in.", rich_markup_mode=None,
                        add_completion=False)
app.add_typer(world_app, name="world")


@world_app.command("generate", short_help="Write COUNT arenas: worlds, maps and pairs.")
def world_generate(
    out_dir: Path = typer.Argument(..., help="Directory to write the set into (new, or empty)."),
    count: int = typer.Option(..., min=1, max=MAX_COUNT, help="How many arenas: OUT_DIR/000, 001, ..."),
    seed: int = typer.Option(..., min=0, help="The set's seed: the same seed and options write the same files. "
                                       "Seed 2027 is the held-out report set: do not tune on it."),
    size: str = typer.Option(",".join(f"{v:g}" for v in DEFAULT_SIZE_M), help="Arena size W,H in metres."),
    min_passage: float = typer.Option(DEFAULT_MIN_PASSAGE_M, min=MIN_PASSAGE_LOW_M, max=MIN_PASSAGE_HIGH_M,
                                      help="The narrowest passage in metres; some pairs need one this narrow."),
    missing: int = typer.Option(DEFAULT_MISSING, min=0, max=MAX_MISSING,
                                help="Obstacles of each world that its map.txt lacks."),
    pairs: int = typer.Option(DEFAULT_PAIRS, min=1, max=MAX_PAIRS, help="Start/goal pairs per world (pairs.txt)."),
) -> None:
    """Write COUNT arenas: NNN/world.txt (the truth), NNN/map.txt (the map the robot is given),
    NNN/pairs.txt (starts and goals reachable on the truth) and worlds.json (how they were made)."""
    from sims.generate.arena import Arena, NoArena, write_world_set
    from sims.generate.files import INDEX_FILE
    from sims.generate.spec import WorldSpec

    if out_dir.exists() and (not out_dir.is_dir() or any(out_dir.iterdir())):
        raise BadInput(f"{out_dir}: not an empty directory: a set goes into a new or empty one")
    try:
        spec = WorldSpec(seed=seed, count=count, size=parse_point(size, "--size"), min_passage=min_passage,
                         missing=missing, pairs=pairs)
    except ValueError as error:
        raise BadInput(str(error)) from None

    def report(arena: Arena) -> None:
        narrow = sum(p.narrow for p in arena.pairs)
        typer.echo(f"{arena.name}: {len(arena.layout.obstacles)} obstacles ({len(arena.missing)} missing from the "
                   f"map), gate: {arena.layout.gate}, {len(arena.pairs)} pairs ({narrow} through the narrowest "
                   "passage)")

    try:
        write_world_set(out_dir, spec, report)
    except NoArena as error:
        raise BadInput(str(error)) from None
    typer.echo(f"wrote {count} arena{'s' if count != 1 else ''} to {out_dir} (index: {out_dir / INDEX_FILE})")
