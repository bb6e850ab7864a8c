"""Run a command and print JSON: its exit status, wall seconds, CPU seconds and peak resident
memory (MB), both from the kernel's rusage of that child alone, and standard error.

Usage: python3 measure.py PROGRAM ARGS...
"""
import json
import os
import subprocess
import sys
import time

t = time.time()
p = subprocess.Popen(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
err = p.stderr.read()
_, status, usage = os.wait4(p.pid, 0)
print(json.dumps({
    "status": os.waitstatus_to_exitcode(status),
    "seconds": time.time() - t,
    "cpu_seconds": usage.ru_utime + usage.ru_stime,
    "max_rss_mb": usage.ru_maxrss / 1024.0,
    "stderr": err.decode("utf-8", "replace"),
}))
