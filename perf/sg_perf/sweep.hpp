// sg-perf --sweep and --sweep-moving: many runs, each in its own process (a
// fresh heap, its own real-time set-up, a bounded wall time), their figures
// in a CSV, plotted with gnuplot. Not real-time code.
#pragma once

#include "options.hpp"

namespace sg::perf {

// N = 4 ... 10,000 in both modes (naive cut where a cycle would take longer
// than options.naive_cut_s): sweep.csv, compute_vs_objects.png,
// latency_histogram.png (incremental at N = 1000) in options.out_dir.
int run_object_sweep(const Options& options);

// The moving fraction 0, 1, 10, 50, 100 % at N (1000 unless --objects), all
// at one period (5000 us unless --period-us): sweep_moving.csv and
// compute_vs_moving.png.
int run_moving_sweep(const Options& options);

}  // namespace sg::perf
