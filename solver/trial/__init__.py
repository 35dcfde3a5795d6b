"""One clogging trial in the ridged test cell: the scene and its derived SI/lattice values
(:mod:`.derive`), the step loop and result (:mod:`.run`), injection (:mod:`.injection`),
progress and clog detection (:mod:`.progress`), health checks (:mod:`.health`) and checkpoints
(:mod:`.checkpoint`).
"""
