"""The world generator: arenas for practice and evaluation (``rmr-tui world generate``).

Each arena is a course-format world (``world.txt``), the incomplete map the robot is given
(``map.txt``: the same world with some obstacles missing) and starts and goals
(``pairs.txt``) reachable on the true world; ``worlds.json`` says how the set was made. The
layout and its promises are in docs/map-formats.md ("Generated worlds"). Modules: ``spec``
(the options and the numbers the promises use), ``shapes`` (polygons), ``layout`` (the
walls), ``pairs``, ``missing`` (what the map lacks), ``files`` (the text) and ``arena``.

Import the module you need (``sims.generate.arena`` and the rest): the package imports
nothing itself, so that reading ``spec`` for the command line's defaults costs no planner.
"""
