"""Host half of selftest.sh: run.py --host calls host(guest) after boot.

Proves the host-driven mode: commands sent into a serving guest, and
screendumps the host takes on its own while the guest waits.
"""


def host(guest):
    def run(cmd):
        status = guest.run(cmd, timeout=30)
        if status != 0:
            raise AssertionError("guest command %r exited %d" % (cmd, status))

    run("fbprobe paint inv")
    guest.screendump("host-inv")
    run("fbprobe check inv")
    run("fbprobe load /tmp/sky.raw")
    guest.screendump("host-restored")
    # A failing command must come back as its status, not hang or abort.
    status = guest.run("exit 3", timeout=30)
    if status != 3:
        raise AssertionError("'exit 3' in the guest came back as %d" % status)
    # A request word of the test's own, answered by a host-side handler.
    guest.handlers["PING"] = lambda args: "pong-" + args
    run('test "$(board req PING 7)" = pong-7')
    guest.end_serving()
