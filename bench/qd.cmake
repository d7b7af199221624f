# MAP-Elites core: archive insertion, variation, cell lookup (Grid and CVT)
ite_add_bench(qd_bench ite::qd)
