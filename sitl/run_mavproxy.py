#!/usr/bin/env python3
"""Runs MAVProxy's ``mavproxy.py`` (from the installed MAVProxy package) with the arguments given,
and ends it at once when standard input closes.

For tests and benchmarks: MAVProxy with ``--daemon`` never reads standard input and runs until it
is killed, so a test process that dies would leave it behind; this wrapper owns standard input
instead, and its parent keeps the write end open (or closes it to stop MAVProxy).

    run_mavproxy.py --master=udpout:127.0.0.1:PORT --out=udp:127.0.0.1:P --daemon ...
"""

import os
import runpy
import sys
import threading


def _exit_on_eof():
    # Read and drop (never hold) what comes: a parent may also give an endless stream.
    while os.read(0, 65536):
        pass
    os._exit(0)


threading.Thread(target=_exit_on_eof, daemon=True).start()
# Python puts this script's folder first on the path; MAVProxy's module loader falls back to a
# bare import of the module's name, and sitl/ has a terrain.py (the mock's) that is not
# MAVProxy's terrain module.
here = os.path.dirname(os.path.abspath(__file__))
sys.path = [p for p in sys.path if os.path.abspath(p or ".") != here]
sys.argv = ["mavproxy.py"] + sys.argv[1:]
runpy.run_module("MAVProxy.mavproxy", run_name="__main__", alter_sys=True)
