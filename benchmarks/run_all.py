"""Run every benchmark in turn (``make bench``); each writes its JSON to benchmarks/results/."""

from __future__ import annotations

import importlib
import sys

BENCHMARKS = (
    ("bench_synth", []),
    ("bench_preprocess", []),
    ("bench_robot", ["--frames", "100000"]),
    ("bench_recognition", ["--quick"]),
    ("bench_flow_overhead", []),
)


def main() -> int:
    failed = []
    for name, argv in BENCHMARKS:
        print(f"== {name} ==", flush=True)
        module = importlib.import_module(f"benchmarks.{name}")
        try:
            module.main(argv)
        except SystemExit as exc:  # argparse / explicit exits
            if exc.code not in (0, None):
                failed.append(name)
        except Exception as exc:  # report and go on with the others
            print(f"{name} failed: {exc}", file=sys.stderr)
            failed.append(name)
    if failed:
        print(f"failed: {', '.join(failed)}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
