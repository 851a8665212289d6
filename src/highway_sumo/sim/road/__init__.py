"""The road in its own coordinates, one road kind (``road.network``) a module: ``kind.py`` (the ``RoadKind``
base class, and every kind found by its ``network`` name), ``frame.py`` (the ``Road`` protocol, and the
straight one-edge road), ``network.py`` (a SUMO network's road along the ego's route: lanes lined up across
edges, lane ends; and a network of the user's), ``ring.py`` (the ring road: positions centred on the ego,
round and round), ``merge.py``, ``lane_drop.py``, ``exit.py`` and ``weave.py`` (the built-in networks),
``net_xml.py`` (netconvert's plain-XML sources they are written with)."""
