"""The simplest walking model of Garcia, Chatterjee, Ruina and Coleman (1998)."""
