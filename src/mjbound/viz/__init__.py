"""Pictures of runs: the headless GL choice (`gl`, before mujoco is imported), videos
and filmstrips (`render`), the Figs. 4-6 style plots (`figures`), the live viewer."""
