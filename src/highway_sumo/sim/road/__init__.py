"""The road in its own coordinates: ``frame.py`` (the ``Road`` protocol, and the straight one-edge road),
``network.py`` (a SUMO network's road along the ego's route: lanes lined up across edges, lane ends) and
``built_in_nets.py`` (the merge, lane-drop and exit networks as plain XML for netconvert)."""
