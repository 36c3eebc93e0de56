"""Meshes: where the cells, faces and nodes of a simulation are, and their ghost layers.

* :mod:`.geometry1d` -- cell volumes and swept face areas of the 1D geometries (r^nu);
* :mod:`.ghosts`     -- the ghost layers: their width and how each boundary kind fills them;
* :mod:`.grid1d`     -- the 1D grid: blocks of material, face motion, the ghosted arrays;
* :mod:`.grid2d`     -- the 2D structured grid: nodes, volumes, face codes, its ghost layers.

Every array that a step reads carries ``NG`` ghost layers beyond each end or
side; kernels loop over the interior and read neighbours from the ghosts.
The boundary conditions fill them (:func:`soilshock.mesh.grid1d.fill_ghosts`,
``grid2d.fill_ghosts``); a neighbouring block or an MPI tile fills them with
its own cells instead, by the same layout.
"""
