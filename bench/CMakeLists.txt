capsim_add_bench(bench_io SOURCES bench_io.cpp DEPS capsim::io)
