# benchmarks: each prints medians and a ratio against a baseline measured in the same run
