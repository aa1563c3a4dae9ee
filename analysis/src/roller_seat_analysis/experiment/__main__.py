"""Dispatch ``python -m roller_seat_analysis.experiment {sweep,optimize,experiment,calibrate} ARGS...`` to the sub-command's ``main``."""
import sys


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    cmds = ("sweep", "optimize", "experiment", "calibrate")
    if not argv or argv[0] not in cmds:
        print(f"usage: python -m roller_seat_analysis.experiment {{{','.join(cmds)}}} ARGS...", file=sys.stderr)
        return 2
    cmd = argv.pop(0)
    if cmd == "sweep":
        from roller_seat_analysis.experiment import sweep as mod
    elif cmd == "calibrate":
        from roller_seat_analysis.experiment import calibrate as mod
    elif cmd == "optimize":
        from roller_seat_analysis.experiment import optimize as mod
    else:
        from roller_seat_analysis.experiment import experiment as mod
    return mod.main(argv)


if __name__ == "__main__":
    sys.exit(main())
