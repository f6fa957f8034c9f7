"""``wavechain run``: the whole chain from wind to deck load (:mod:`wavechain.chain`).

::

    wavechain run [CHAIN.toml] [--out DIR] [--seed N] [--fast] [--from STAGE] [--until STAGE] [--resume]
                  [--set TABLE.KEY=VALUE ...]
"""

from __future__ import annotations

import dataclasses
import logging
import shlex
import sys
import time
from pathlib import Path

from wavebase.config import setting_override
from wavebase.errors import ConfigError

__all__ = ["register"]

#: What ``--fast`` changes: an 8 km hindcast grid and 5 cm SPH particles with 2 of them in the design
#: crest (the default flume scale of 1:44 at half its resolution: an eighth of the SPH cost).
FAST = {"hindcast.dx": 8000.0, "sph.dx": 0.05, "scale.crest_spacings": 2.0}


def run(args) -> int:
    from wavebase.files import refuse_to_replace_input
    from wavebase.runs import folder_lock
    from wavechain.chain import dump_chain, load_chain, run_chain

    logging.basicConfig(level=logging.WARNING, format="%(levelname)s %(name)s: %(message)s", stream=sys.stderr)
    overrides = dict(FAST) if args.fast else {}
    overrides.update(setting_override(s, "sph.dx=0.05") for s in (args.set or []))
    chain = load_chain(args.chain, overrides)
    if args.seed is not None:
        if args.seed < 0:
            raise ConfigError(f"--seed: expected an integer >= 0, got {args.seed}")
        chain = dataclasses.replace(chain, chain=dataclasses.replace(chain.chain, seed=args.seed))
    out = Path(args.out) if args.out else Path("runs") / chain.chain.name
    if args.chain is not None:
        refuse_to_replace_input(args.chain, out / "chain.toml", dump_chain(chain))
    t0 = time.perf_counter()
    with folder_lock(out):
        try:
            run_chain(chain, out, first=args.first, last=args.until, resume=args.resume)
        except KeyboardInterrupt:
            print(f"wavechain run: interrupted; the hot start or checkpoint of the stage in progress is written in "
                  f"{out}; continue with: {resume_command(args, out)}", file=sys.stderr)
            raise
    print(f"wavechain run: stages {args.first}..{args.until} done in {time.perf_counter() - t0:.1f} s; "
          f"report {out / 'report' / 'report.md'}" if args.until == "report" else
          f"wavechain run: stages {args.first}..{args.until} done in {time.perf_counter() - t0:.1f} s in {out}")
    return 0


def resume_command(args, out: Path) -> str:
    """The command line that continues the chain run of ``args`` in ``out``."""
    words = ["wavechain", "run"] + ([args.chain] if args.chain else []) + ["--out", str(out)]
    words += ["--fast"] if args.fast else []
    words += ["--seed", str(args.seed)] if args.seed is not None else []
    words += ["--from", args.first] if args.first != "hindcast" else []
    words += ["--until", args.until] if args.until != "report" else []
    for item in args.set or []:
        words += ["--set", item]
    return shlex.join(words + ["--resume"])


def register(subparsers) -> None:
    """Add the ``run`` subcommand."""
    from wavechain.chain_file import STAGES

    p = subparsers.add_parser(
        "run", help="the whole chain: hindcast -> buoy skill -> sea state -> flume signal -> SPH deck -> report",
        description="Run the chain file (default data/chain.toml, the sample storm): hindcast the storm, score it "
                    "against the buoy, take the sea state at the storm peak, Froude-scale it, make the piston signal "
                    "(NewWave or equal-component focused design wave, or irregular sea), run the SPH deck flume "
                    "and write DIR/report/report.md. "
                    "Each stage writes DIR/<nn_stage>/ and reads only the earlier stages' files, so --from reruns "
                    "from any stage. Stages: " + ", ".join(STAGES) + ".")
    p.add_argument("chain", nargs="?", default=None, metavar="CHAIN.toml",
                   help="chain file (TOML; default data/chain.toml; schema in wavechain/chain_file.py)")
    p.add_argument("--out", metavar="DIR", help="run folder (default runs/<[chain] name>)")
    p.add_argument("--seed", type=int, metavar="N",
                   help="seed (integer >= 0) of the irregular realisation's random phases (overrides [chain] seed)")
    p.add_argument("--fast", action="store_true",
                   help="coarse smoke run: hindcast grid 8000 m (not the chain's [hindcast] dx), SPH particle "
                        "spacing 0.05 m (model) and 2 spacings in the design crest ([scale] crest_spacings; "
                        "about 1/8 of the SPH cost)")
    p.add_argument("--from", dest="first", default="hindcast", choices=STAGES, metavar="STAGE",
                   help="first stage to run, reading the earlier stages' files from DIR (one of %(choices)s)")
    p.add_argument("--until", default="report", choices=STAGES, metavar="STAGE",
                   help="last stage to run (default report)")
    p.add_argument("--resume", action="store_true",
                   help="continue an interrupted run in DIR: the stages finished there (DIR/stages.toml) are kept and "
                        "the first unfinished one continues from its hot start (hindcast) or checkpoint (sph); Ctrl-C "
                        "writes those and prints this command")
    p.add_argument("--set", action="append", metavar="TABLE.KEY=VALUE",
                   help="override a chain-file key, TOML value in the chain file's units, e.g. --set sph.dx=0.03 "
                        "(m) or --set signal.kind=\"irregular\" (repeatable)")
    p.set_defaults(func=run)
