ite_add_bench(gp_bench ite::gp)
