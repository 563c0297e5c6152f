"""`laughsynth live` to a Live Link Face receiver on this machine: what Unreal would get.

    python scripts/live_link_demo.py [--seconds 3] [--intensity 0.8] [--port 0]

Binds a UDP socket on 127.0.0.1 (the port Unreal's Live Link Face source listens on is 11111;
0 picks a free one), runs ``laughsynth live --udp 127.0.0.1:PORT --duration SECONDS`` in a
subprocess, decodes every packet (:func:`laughsynth.stream.read_live_link_packet`) and prints
one second of frames' JawOpen, MouthSmileLeft and CheekSquintLeft as bars, then the packets
received, frame numbers missing, and how regularly they arrived (the spacing of arrivals
against 1 / fps: median and 99th percentile of the deviation, ms).
"""

from __future__ import annotations

import argparse
import socket
import subprocess
import sys
import time

import numpy as np

from laughsynth.export.arkit import ARKIT_NAMES
from laughsynth.stream import read_live_link_packet

SHOWN = ("JawOpen", "MouthSmileLeft", "CheekSquintLeft")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=3.0)
    parser.add_argument("--intensity", type=float, default=0.8)
    parser.add_argument("--port", type=int, default=0)
    args = parser.parse_args()

    receiver = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    receiver.bind(("127.0.0.1", args.port))
    receiver.settimeout(30.0)  # the first frame waits for the pulse faces (about a second)
    port = receiver.getsockname()[1]
    command = [sys.executable, "-m", "laughsynth", "live", "--udp", f"127.0.0.1:{port}",
               "--duration", str(args.seconds), "--intensity", str(args.intensity)]
    print("$ " + " ".join(command[2:]).replace("-m laughsynth", "laughsynth"))
    player = subprocess.Popen(command, stderr=subprocess.PIPE, text=True)
    packets, arrivals = [], []
    while True:
        try:
            data = receiver.recv(65536)
        except TimeoutError:
            break
        arrivals.append(time.monotonic())
        packets.append(read_live_link_packet(data))
        receiver.settimeout(1.0)  # then frames come every 1 / fps
        if player.poll() is not None and len(packets) > 1:
            receiver.settimeout(0.2)
    player.wait()
    columns = [ARKIT_NAMES.index(name) for name in SHOWN]
    print(f"{'frame':>5}  " + "  ".join(f"{name:<22}" for name in SHOWN))
    for packet in packets[10:36]:  # every frame: a pulse lasts about five
        bars = "  ".join(f"{'#' * int(round(16 * packet['values'][c])):<16} "
                         f"{packet['values'][c]:4.2f} " for c in columns)
        print(f"{packet['frame']:>5}  {bars}")
    frames = [p["frame"] for p in packets]
    fps = packets[0]["fps"] if packets else 25.0
    missing = sorted(set(range(max(frames) + 1)) - set(frames)) if frames else []
    spacing = np.diff(arrivals) * 1e3 - 1e3 / fps
    print(f"subject {packets[0]['subject']!r}, {len(packets)} packets at {fps:g} fps, "
          f"{len(missing)} frame numbers missing")
    print(f"arrival spacing minus 1/fps: median {np.median(np.abs(spacing)):.2f} ms, "
          f"p99 {np.percentile(np.abs(spacing), 99):.2f} ms")
    print(player.stderr.read().strip())


if __name__ == "__main__":
    main()
