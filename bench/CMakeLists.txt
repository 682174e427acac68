# Benchmarks: never tests; each prints its figures beside their goals. Run with ./capsim bench <name>.
capsim_add_bench(bench_lbm SOURCES bench_lbm.cpp DEPS capsim::fluid OpenMP::OpenMP_CXX)
capsim_add_bench(bench_ibm SOURCES bench_ibm.cpp DEPS capsim::fluid OpenMP::OpenMP_CXX)
