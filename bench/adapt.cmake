# M-BOA adaptation: proposal time on a 15,625-entry map, a whole 20-trial adaptation
ite_add_bench(adapt_bench ite::adapt)
