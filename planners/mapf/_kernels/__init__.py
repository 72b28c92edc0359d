"""numba kernels of the MAPF solvers. Private: the public API never exposes them.

Conventions shared by every kernel: the free cells of the grid are the vertices
``0 .. V-1``; ``nbr`` is a ``(V, 4)`` int32 table of 4-neighbours padded with -1 and
``deg`` their count; ``dist`` is an ``(N, V)`` int32 table, row ``i`` the BFS distance of
every vertex to agent ``i``'s goal; configurations are int32 arrays of one vertex per agent.
"""
