#!/usr/bin/env python3
"""Benchmark of the device codecs: prints figures, asserts nothing.

Through ``orchard_plugins._devices`` from Python, i.e. including the pybind11 call and the numpy
output the drivers pay:

- RPLIDAR A1 sample decoder: samples/s for read chunks of 800 bytes (what the driver reads per
  20 ms at 8000 samples/s) and 4096 bytes, and the driver's whole per-chunk path (decode, cut
  into revolutions, ``build_scan`` per revolution);
- RPLIDAR A1 legacy EXPRESS_SCAN decoder (84-byte capsules, checksum, interpolation and angle
  compensation): samples/s for chunks of 210 bytes (20 ms at the A1's express 4000 samples/s)
  and 4096 bytes, and the driver path in express mode;
- STM32 frame decoder: frames/s of 23-byte WHEEL_STATE frames in 4096-byte chunks;
- the CPU share of one core needed at the A1's 8000 samples/s (= 8000 / throughput) and the
  ratio throughput / 8000. Targets: ratio >= 100, share < 5%. The express rows use the same
  8000 samples/s yardstick although the A1's express mode delivers 4000, so their margin is
  twice the printed one.

Every figure is the median of ``--reps`` runs of ``--samples`` samples (frames) each.

A paced run then feeds each lidar stream at its real rate (SCAN at 8000 samples/s in 20 ms
chunks, EXPRESS_SCAN at 4000 samples/s) for ``--paced`` seconds through the driver path and
prints the CPU time this thread used divided by the wall time: the measured core share.

Usage: python bench/bench_protocols.py [--reps 7] [--samples 200000] [--paced 2] [--json out.json]
"""
import argparse
import json
import statistics
import sys
import time

import numpy as np

from orchard_plugins import _devices
from orchard_plugins.drivers.rplidar import LidarParams, RplidarA1

_rp = _devices.rplidar
_base = _devices.base
A1_RATE = 8000.0  # [samples/s] RPLIDAR A1 datasheet sample rate
TARGET_RATIO = 100.0
TARGET_SHARE = 0.05


def lidar_stream(n, per_rev=1000, seed=0):
    rng = np.random.default_rng(seed)
    i = np.arange(n)
    angle = np.round((i % per_rev) * 360.0 / per_rev * 64).astype(np.uint16)
    dist = rng.integers(600, 48000, n).astype(np.uint16)
    quality = np.full(n, 47, np.uint8)
    start = (i % per_rev == 0).astype(np.uint8)
    desc = _rp.encode_descriptor(_rp.known_descriptor(_rp.RESP_SCAN))
    return desc + _rp.encode_samples(angle, dist, quality, start)


def lidar_express_stream(n, per_rev=500, seed=0):
    """Capsules of n samples (n // 32 capsules) at per_rev samples per revolution."""
    rng = np.random.default_rng(seed)
    caps = max(2, n // 32)
    step_q6 = 360.0 * 64 * 32 / per_rev  # [deg/64] per capsule
    omega = np.mod(np.round(np.arange(caps) * step_q6), 23040).astype(np.uint16)
    start = np.zeros(caps, np.uint8)
    start[0] = 1
    dist = rng.integers(150, 12000, (caps, 32)).astype(np.uint16)
    dtheta = rng.integers(-32, 32, (caps, 32)).astype(np.int8)
    desc = _rp.encode_descriptor(_rp.known_descriptor(_rp.RESP_EXPRESS_SCAN))
    return desc + _rp.encode_capsules(omega, start, dist, dtheta)


def chunks(data, size):
    return [data[i:i + size] for i in range(0, len(data), size)]


def time_lidar_decoder(parts):
    dec = _rp.Decoder()
    t0 = time.perf_counter()
    n = 0
    for p in parts:
        n += len(dec.feed(p).samples)
    return n, time.perf_counter() - t0


def time_lidar_driver_path(parts, mode="standard"):
    """Decoder + revolution split + build_scan, as RplidarA1 and the ROS node do per chunk."""
    params = _rp.ScanBuildParams()
    built = []
    drv = RplidarA1(LidarParams(), on_scan=lambda rev: built.append(_rp.build_scan(rev.samples, params)))
    drv.scan_mode_active = mode
    dec = _rp.Decoder()
    t0 = time.perf_counter()
    n = 0
    for p in parts:
        s = dec.feed(p).samples
        n += len(s)
        drv._add_samples(s, time.monotonic())
    return n, time.perf_counter() - t0


def time_lidar_express_driver_path(parts):
    return time_lidar_driver_path(parts, mode="express")


def time_base_decoder(parts):
    dec = _base.FrameDecoder()
    t0 = time.perf_counter()
    n = 0
    for p in parts:
        n += len(dec.feed(p))
    return n, time.perf_counter() - t0


def paced_share(data, rate, bytes_per_sample, seconds, mode):
    """Driver path fed in 20 ms chunks at `rate` samples/s: (thread CPU s / wall s, samples)."""
    params = _rp.ScanBuildParams()
    drv = RplidarA1(LidarParams(), on_scan=lambda rev: _rp.build_scan(rev.samples, params))
    drv.scan_mode_active = mode
    dec = _rp.Decoder()
    chunk = int(round(rate * 0.02 * bytes_per_sample))
    parts = chunks(data, chunk)
    cpu0, t0 = time.thread_time(), time.monotonic()
    n, i = 0, 0
    while time.monotonic() - t0 < seconds:
        s = dec.feed(parts[i % len(parts)]).samples
        n += len(s)
        drv._add_samples(s, time.monotonic())
        i += 1
        time.sleep(max(0.0, t0 + 0.02 * i - time.monotonic()))
    return (time.thread_time() - cpu0) / (time.monotonic() - t0), n


def median_rate(fn, parts, reps):
    rates = []
    for _ in range(reps):
        n, dt = fn(parts)
        rates.append(n / dt)
    return statistics.median(rates)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=7)
    ap.add_argument("--samples", type=int, default=200000)
    ap.add_argument("--paced", type=float, default=2.0, help="[s] per paced run (0 = skip)")
    ap.add_argument("--json", help="write the figures to this file")
    args = ap.parse_args(argv)

    data = lidar_stream(args.samples)
    express = lidar_express_stream(args.samples)
    frames = b"".join(_base.encode(_base.WheelState(i, i, -i, 100, -100), i & 0xFF) for i in range(args.samples))
    rows = []
    for name, fn, parts, unit in (
        ("rplidar decoder, 800 B chunks", time_lidar_decoder, chunks(data, 800), "samples/s"),
        ("rplidar decoder, 4096 B chunks", time_lidar_decoder, chunks(data, 4096), "samples/s"),
        ("rplidar driver path, 800 B chunks", time_lidar_driver_path, chunks(data, 800), "samples/s"),
        ("rplidar express decoder, 210 B chunks", time_lidar_decoder, chunks(express, 210), "samples/s"),
        ("rplidar express decoder, 4096 B chunks", time_lidar_decoder, chunks(express, 4096), "samples/s"),
        ("rplidar express driver path, 210 B", time_lidar_express_driver_path, chunks(express, 210), "samples/s"),
        ("stm32 frame decoder, 4096 B chunks", time_base_decoder, chunks(frames, 4096), "frames/s"),
    ):
        rate = median_rate(fn, parts, args.reps)
        row = dict(name=name, rate=rate, unit=unit)
        if unit == "samples/s":
            row["ratio_to_a1"] = rate / A1_RATE
            row["cpu_share_at_a1"] = A1_RATE / rate
        rows.append(row)

    print("device codec throughput (median of %d runs, %d samples/frames each)" % (args.reps, args.samples))
    print("%-40s %22s %10s %17s" % ("case", "throughput", "x A1 rate", "core share @8k/s"))
    for r in rows:
        rate = "%.3g %s" % (r["rate"], r["unit"])
        if "ratio_to_a1" in r:
            ok = r["ratio_to_a1"] >= TARGET_RATIO and r["cpu_share_at_a1"] < TARGET_SHARE
            print("%-40s %22s %10.0f %16.3f%% %s" % (r["name"], rate, r["ratio_to_a1"],
                                                     100 * r["cpu_share_at_a1"], "ok" if ok else "MISSES TARGET"))
        else:
            print("%-40s %22s" % (r["name"], rate))
    print("targets: >= %.0fx the A1's %.0f samples/s, < %.0f%% of one core" % (TARGET_RATIO, A1_RATE,
                                                                           100 * TARGET_SHARE))
    if args.paced > 0:
        print("paced driver path (decode + revolutions + build_scan), %.1f s each:" % args.paced)
        for name, stream, rate, bps, mode in (
            ("SCAN at 8000 samples/s", data, 8000.0, 5.0, "standard"),
            ("EXPRESS_SCAN at 4000 samples/s", express, 4000.0, 84.0 / 32.0, "express"),
        ):
            share, n = paced_share(stream, rate, bps, args.paced, mode)
            ok = share < TARGET_SHARE
            print("  %-34s %8.3f%% of one core (measured, %d samples) %s" % (
                name, 100 * share, n, "ok" if ok else "MISSES TARGET"))
            rows.append(dict(name="paced " + name, measured_cpu_share=share, samples=n))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
