# MAP-Elites core: archive insertion, variation, cell lookup (Grid and CVT)
ite_add_bench(qd_bench ite::qd)
# the task of hucebot/fast_map-elites (10-D arm, 64 x 64 grid, batch 128), beside its Python twin
# bench/arm10_python.py (docs/benchmarks.md, "Python")
ite_add_bench(arm10_bench ite::qd)
