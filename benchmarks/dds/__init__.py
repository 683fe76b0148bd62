"""Helpers of ``benchmarks.bench_dds_frames``: the camera and controller processes."""
