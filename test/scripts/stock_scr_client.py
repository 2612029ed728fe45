#!/usr/bin/python3
"""A minimal SCR client as the championship's sample clients and snakeoil write one.

It speaks only the stock protocol: it identifies with `SCR(init ...)`, reads states with a
regular expression, and sends actions the way sloppy clients do: `(focus 360)` (the SCR Java
client's default), an accel above 1, and a key of its own (`nitro`). It steers along the
track axis, shifts like the sample driver and prints one line per tick it reached:

    tick N speed_mps S focus F

then `done` when it stops. With --ticks it simply closes its socket after that many states,
as a client that quits mid-race does. Used by test/unit/torcs_stock_client_test.cpp.
"""
import argparse
import re
import socket
import sys

GROUP = re.compile(r"\((\w+)((?: [^()]*)?)\)")


def parse(text):
    state = {}
    for name, values in GROUP.findall(text):
        state[name] = [float(v) for v in values.split()]
    return state


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--port", type=int, required=True)
    ap.add_argument("--ticks", type=int, default=0, help="close the socket after this many states (0: race end)")
    ap.add_argument("--accel", type=float, default=1.3, help="accel sent while below the target speed")
    ap.add_argument("--target-kmh", type=float, default=90.0)
    ap.add_argument("--identify-timeout", type=float, default=30.0)
    args = ap.parse_args()

    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    server = ("127.0.0.1", args.port)
    angles = " ".join(str(a) for a in range(-90, 91, 10))
    tries = int(args.identify_timeout / 0.2)
    sock.settimeout(0.2)
    for _ in range(tries):
        sock.sendto(("SCR(init " + angles + ")").encode(), server)
        try:
            data, _ = sock.recvfrom(1000)
        except socket.timeout:
            continue
        if data.startswith(b"***identified***"):
            break
    else:
        print("not identified", flush=True)
        return 2

    sock.settimeout(10.0)
    ticks = 0
    gear = 1
    while args.ticks == 0 or ticks < args.ticks:
        data, _ = sock.recvfrom(1000)
        text = data.rstrip(b"\0").decode()
        if text.startswith("***"):
            print(text.strip("*"), flush=True)
            break
        s = parse(text)
        ticks += 1
        speed_kmh = s["speedX"][0]
        rpm = s["rpm"][0]
        gear = int(s["gear"][0])
        if gear < 1:
            gear = 1
        elif gear < 6 and rpm > 6000:
            gear += 1
        elif gear > 1 and rpm < 3000:
            gear -= 1
        steer = (s["angle"][0] - 0.5 * s["trackPos"][0]) / 0.366519
        accel = args.accel if speed_kmh < args.target_kmh else 0.0
        print("tick %d speed_mps %.3f focus %.1f" % (ticks, speed_kmh / 3.6, s["focus"][0]), flush=True)
        action = "(accel %g)(brake 0)(gear %d)(steer %g)(clutch 0)(focus 360)(meta 0)(nitro 1)" % (
            accel, gear, steer)
        sock.sendto(action.encode(), server)
    sock.close()
    print("done", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
