"""The road in its own coordinates: ``frame.py`` (the ``Road`` protocol, and the straight one-edge road),
``network.py`` (a SUMO network's road along the ego's route: lanes lined up across edges, lane ends) and
``ring.py`` (the ring road: positions centred on the ego, round and round) and ``built_in_nets.py`` (the
merge, lane-drop, exit and ring networks as plain XML for netconvert)."""
