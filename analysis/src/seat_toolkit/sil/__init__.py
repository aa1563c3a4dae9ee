"""Software-in-the-loop runner behind ``tools/sil``: the plant and the ECU firmware as two processes on a bus.

Modules
-------
cli
    The command line: options, their checks (bad input: one line, exit 2) and the run's top-level flow.
run
    One run's processes: recorder, ECU and plant on this machine, or in the vcan guest (``tools/vcan_vm``).
procs
    Child processes (own process groups, killed on any exit path; a process-wide registry that a sweep's stop
    kills), LCM multicast on loopback, the build tree.
result
    The facts read from a run's files and the one-line result.
timer
    The realtime timer statistics and their verdict against the machine's own baseline (standard library only).
"""
