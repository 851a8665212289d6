"""The SUMO files of the scenario: the highway network and the vehicle types.

The straight highway is written as plain-XML sources (nodes, edges, a netconvert configuration)
and compiled by the ``netconvert`` that ships with the eclipse-sumo wheel. The paper road is
committed in ``sumo_net/``; any other road is built on the fly into a cache folder.

IDM parameters map onto SUMO's ``carFollowModel="IDM"`` vType attributes as
a_max -> accel, b -> decel (also the b of sqrt(a*b) in eq. 2), T -> tau, delta -> delta and
d0 -> minGap (bumper to bumper; see IdmConfig for the centre-to-centre reading of the paper's 10 m).
"""

from __future__ import annotations

import hashlib
import os
import re
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

import sumolib

from highway_sumo.config import EnvConfig, RoadConfig
from highway_sumo.errors import ConfigError, SumoError
from highway_sumo.files import atomic_write_text, ensure_writable
from highway_sumo.sim.road.kind import road_kind

EDGE_ID = "highway"
ROUTE_ID = "highway_route"
EGO_ROUTE_ID = "ego_route"  # a network's: the ego's route (the straight road's cars all share ROUTE_ID)
TRAFFIC_TYPE = "traffic"
EGO_TYPE = "ego"
EGO_ID = "ego"

NET_BASENAME = "highway"
REPO_NET_DIR = Path(__file__).resolve().parents[3] / "sumo_net"


def sumo_home() -> Path:
    """The SUMO install of the eclipse-sumo wheel, or one clear error."""
    try:
        import sumo  # the eclipse-sumo wheel
    except ImportError:
        raise SumoError(
            "SUMO is not installed: the Python package 'eclipse-sumo' is missing "
            "(pip install eclipse-sumo==1.28.0, or pip install -e . in this repository)"
        ) from None
    return Path(sumo.SUMO_HOME)


def sumo_binary(name: str) -> Path:
    path = sumo_home() / "bin" / name
    if not path.exists():
        raise SumoError(f"the SUMO binary '{name}' is missing: expected it at {path}")
    return path


def network_sources(road: RoadConfig) -> dict[str, str]:
    """The plain-XML sources of the road's network (its kind's, sim/road/kind.py), by file name."""
    return road_kind(road).sources(NET_BASENAME)


def ego_route(road: RoadConfig) -> tuple[str, ...]:
    """The ego's route on a network: ``road.ego_route``, or the built-in network's main route."""
    return road_kind(road).ego_route


def routes_xml(config: EnvConfig) -> str:
    """The vehicle types (IDM with the paper's parameters) and the routes: the straight road's one, or
    on a network the ego's and the traffic's flows."""
    idm, veh = config.idm, config.vehicle
    common = (
        f'carFollowModel="IDM" accel="{idm.a_max:g}" decel="{idm.b:g}" '
        f'emergencyDecel="{idm.emergency_decel:g}" tau="{idm.time_headway_s:g}" '
        f'minGap="{config.min_gap_m:g}" delta="{idm.delta:g}" stepping="{config.simulation.step_s:g}" '
        f'length="{veh.length_m:g}" width="{veh.width_m:g}" speedDev="0" collisionMinGapFactor="0"'
    )
    ego = f'    <vType id="{EGO_TYPE}" {common} maxSpeed="{config.ego.max_speed_mps:g}" color="1,0.5,0"/>\n'
    limit = config.road.speed_limit_mps
    rows = road_kind(config.road).route_rows(config)
    if rows is not None:  # the road's own routes (the straight road's one, the ring's laps): the cars are placed
        return (
            "<routes>\n"
            f'    <vType id="{TRAFFIC_TYPE}" {common} maxSpeed="{limit:g}" color="0.2,0.7,0.3"/>\n'
            f"{ego}{rows}"
            "</routes>\n"
        )
    # A flow's cars draw their desired speed (IDM's v0) as a factor of the lane's limit: SUMO's own draw,
    # from the episode's SUMO seed. SUMO has no uniform speed factor: a normal cut to the range, with the
    # mean and spread of the uniform draw of the straight road's traffic.
    t = config.traffic
    low, high = t.desired_speed_mps or t.initial_speed_mps
    flows = "".join(
        f'    <flow id="flow{k}" type="{TRAFFIC_TYPE}" begin="0" end="1000000" '
        f'period="exp({f.vehicles_per_hour / 3600:.6g})" departLane="{f.depart_lane}" departSpeed="desired">\n'
        f'        <route edges="{" ".join(f.route)}"/>\n'
        "    </flow>\n"
        for k, f in enumerate(t.flows)
    )
    mean, spread = (low + high) / 2 / limit, (high - low) / limit / 12 ** 0.5
    factor = f"normc({mean:.6g},{spread:.6g},{low / limit:.6g},{high / limit:.6g})"
    return (
        "<routes>\n"
        f'    <vType id="{TRAFFIC_TYPE}" {common} maxSpeed="{limit:g}" speedFactor="{factor}" '
        f'laneChangeModel="LC2013" color="0.2,0.7,0.3"/>\n'
        f"{ego}"
        f'    <route id="{EGO_ROUTE_ID}" edges="{" ".join(ego_route(config.road))}"/>\n'
        f"{flows}"
        "</routes>\n"
    )


def strip_generated_header(net_xml: str) -> str:
    """netconvert's output without its leading comment (which holds the date)."""
    return re.sub(r"<!--.*?-->\s*", "", net_xml, count=1, flags=re.S)


def build_network(road: RoadConfig, out_dir: Path) -> Path:
    """Write the sources into ``out_dir`` and compile them with netconvert; returns the .net.xml."""
    out_dir.mkdir(parents=True, exist_ok=True)
    sources = network_sources(road)
    with tempfile.TemporaryDirectory(dir=out_dir) as tmp:
        # Build in a private folder, then move the files in: parallel builders never see half a net.
        for name, text in sources.items():
            (Path(tmp) / name).write_text(text)
        proc = subprocess.run(
            [str(sumo_binary("netconvert")), "-c", f"{NET_BASENAME}.netccfg"],
            cwd=tmp, capture_output=True, text=True,
        )
        if proc.returncode != 0:
            raise SumoError(f"netconvert failed in {out_dir}: {proc.stderr.strip() or proc.stdout.strip()}")
        net = out_dir / f"{NET_BASENAME}.net.xml"
        for name in [*sources, net.name]:
            if _same_but_the_header(Path(tmp) / name, out_dir / name):
                continue  # only netconvert's date would change: a tracked net stays as it is
            os.replace(Path(tmp) / name, out_dir / name)
    return net


def _same_but_the_header(new: Path, old: Path) -> bool:
    try:
        return strip_generated_header(new.read_text()) == strip_generated_header(old.read_text())
    except OSError:
        return False


def cache_dir() -> Path:
    return Path(os.environ.get("HIGHWAY_SUMO_CACHE", Path.home() / ".cache" / "highway-sumo"))


def _digest(*texts: str) -> str:
    return hashlib.sha256("\0".join(texts).encode()).hexdigest()[:16]


def _committed_net_matches(road: RoadConfig) -> bool:
    if road.network != "straight":
        return False
    sources = network_sources(road)
    try:
        return all((REPO_NET_DIR / n).read_text() == t for n, t in sources.items()) and (
            REPO_NET_DIR / f"{NET_BASENAME}.net.xml"
        ).exists()
    except OSError:
        return False


@dataclass(frozen=True)
class ScenarioFiles:
    net: Path
    routes: Path
    user_routes: Path | None = None  # traffic.routes_file, read after ours (it may use our vTypes)

    @property
    def route_files(self) -> str:
        return ",".join(str(p) for p in (self.routes, self.user_routes) if p is not None)


def _user_file(value: str, key: str) -> Path:
    path = Path(value).expanduser().resolve()
    if not path.is_file():
        raise ConfigError(f"{key}: no such file {path}")
    return path


def _check_user_routes(path: Path) -> None:
    """A routes file of the user's must not name a vehicle, flow or trip ``ego``: that id is the ego's."""
    try:
        for item in sumolib.xml.parse(str(path), ["vehicle", "flow", "trip"]):  # one pass over the file
            if item.id == EGO_ID:
                raise ConfigError(f"traffic.routes_file {path}: a <{item.name}> has the id {EGO_ID!r}, which is the "
                                  "ego's own: give it another")
    except ConfigError:
        raise
    except Exception as err:  # sumolib raises whatever its XML parser raised
        raise ConfigError(f"traffic.routes_file {path}: not a readable SUMO routes file ({err})") from None


def scenario_files(config: EnvConfig) -> ScenarioFiles:
    """The net and routes for ``config``: the committed net when the road is the paper's, a user's
    ``road.net_file``, else a cached build."""
    user_routes = _user_file(config.traffic.routes_file, "traffic.routes_file") if config.traffic.routes_file else None
    if user_routes is not None:
        _check_user_routes(user_routes)
    if config.road.network == "file":
        net = _user_file(config.road.net_file, "road.net_file")
    elif _committed_net_matches(config.road):
        net = REPO_NET_DIR / f"{NET_BASENAME}.net.xml"
    else:
        folder = cache_dir() / "nets" / _digest(*network_sources(config.road).values())
        net = folder / f"{NET_BASENAME}.net.xml"
        if not net.exists():
            build_network(config.road, folder)
    routes_text = routes_xml(config)
    routes = cache_dir() / "routes" / f"{_digest(routes_text)}.rou.xml"
    if not routes.exists():
        atomic_write_text(routes, routes_text)
    return ScenarioFiles(net=net, routes=routes, user_routes=user_routes)


def gui_config(step_s: float) -> str:
    """A SUMO configuration of the committed files, for sumo-gui and SUMO's tools/fcdReplay.py."""
    return (
        "<configuration>\n"
        "    <input>\n"
        f'        <net-file value="{NET_BASENAME}.net.xml"/>\n'
        f'        <route-files value="{NET_BASENAME}.rou.xml"/>\n'
        "    </input>\n"
        "    <time>\n"
        f'        <step-length value="{step_s:g}"/>\n'
        "    </time>\n"
        "</configuration>\n"
    )


def write_committed_files(config: EnvConfig, out_dir: Path = REPO_NET_DIR) -> list[Path]:
    """Regenerate ``sumo_net/``: sources, net, vehicle types and a sumo-gui configuration (``build-net``)."""
    ensure_writable(Path(out_dir))  # a file where the folder goes: one line, before netconvert runs
    net = build_network(config.road, out_dir)
    routes = out_dir / f"{NET_BASENAME}.rou.xml"
    atomic_write_text(routes, routes_xml(config))
    sumocfg = out_dir / f"{NET_BASENAME}.sumocfg"
    atomic_write_text(sumocfg, gui_config(config.simulation.step_s))
    return [out_dir / n for n in network_sources(config.road)] + [net, routes, sumocfg]
