"""What every config section shares: strict types, the section base class, YAML loading with errors
that name the file and line, deep merges of overrides, and the shipped configs by name."""

from __future__ import annotations

import difflib
from pathlib import Path
from typing import Annotated, Any, Mapping, get_args

import yaml
from pydantic import BaseModel, ConfigDict, Field, Strict, ValidationError, model_validator

from highway_sumo.errors import ConfigError
from highway_sumo.seeds import MAX_RUN_SEED


# Counts and switches take no look-alikes: `true` is not 1, 3.5 is not 3, "yes" is not true.
Int = Annotated[int, Strict()]
Bool = Annotated[bool, Strict()]
PositiveInt = Annotated[int, Strict(), Field(gt=0)]
RunSeed = Annotated[int, Strict(), Field(ge=0, lt=MAX_RUN_SEED)]


def _takes_float(annotation: Any) -> bool:
    """Whether a field's type is a float (alone, optional, or inside a tuple/list/dict) and not a bool."""
    if annotation is float:
        return True
    args = get_args(annotation)
    return bool(args) and bool not in args and any(_takes_float(a) for a in args if a is not type(None))


def _bools_in(value: Any) -> bool:
    if isinstance(value, bool):
        return True
    if isinstance(value, (list, tuple)):
        return any(_bools_in(v) for v in value)
    if isinstance(value, dict):
        return any(_bools_in(v) for v in value.values())
    return False


class Section(BaseModel):
    """A config section: unknown keys, non-finite numbers and `true` where a number goes are refused."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    @model_validator(mode="before")
    @classmethod
    def _no_bools_for_numbers(cls, data: Any) -> Any:
        # pydantic's lax mode reads `true` as 1.0 for a float; counts are already Strict ints.
        if isinstance(data, dict):
            for name, field in cls.model_fields.items():
                if name in data and _takes_float(field.annotation) and _bools_in(data[name]):
                    raise ValueError(f"{name}: expected a number, got {data[name]!r}")
        return data


def _range_ok(lo_hi: tuple[float, float], name: str) -> None:
    lo, hi = lo_hi
    if lo > hi:
        raise ValueError(f"{name}: lower bound {lo} is above upper bound {hi}")


def _merge(base: dict[str, Any], overrides: Mapping[str, Any]) -> dict[str, Any]:
    """Deep-merge ``overrides`` into ``base``; a dotted key ``"a.b"`` addresses ``base["a"]["b"]``."""
    out = dict(base)
    for key, value in overrides.items():
        head, _, rest = key.partition(".")
        if rest:
            value = {rest: value}
        if isinstance(value, Mapping) and isinstance(out.get(head), Mapping):
            out[head] = _merge(out[head], value)
        else:
            out[head] = value
    return out


# highway-env's config keys, and where their meaning lives here (an unknown key names its equivalent).
HIGHWAY_ENV_KEYS = {
    "lanes_count": "road.lanes", "vehicles_count": "traffic.vehicles", "vehicles_density": "traffic.density",
    "duration": "simulation.episode_s", "policy_frequency": "simulation.policy_period_s (its inverse)",
    "simulation_frequency": "simulation.step_s (its inverse)", "collision_reward": "reward.collision_weight",
    "right_lane_reward": "reward.lane_weight", "high_speed_reward": "reward.speed_weight",
    "lane_change_reward": "reward.lane_change_cost", "normalize_reward": "reward.normalise",
    "initial_lane_id": "ego.start_lane", "ego_spacing": "traffic.spacing_base_m",
    "other_vehicles_type": "traffic.source (and mobil, idm)", "controlled_vehicles": "(one ego here)",
    "reward_speed_range": "ego.max_speed_mps (eq. 27's v_max)",
}


def _fields_at(model: type[BaseModel] | None, loc: tuple) -> dict | None:
    """The fields of the section at ``loc`` (its parent's, for a key), walking down from ``model``."""
    for part in loc:
        if model is None or not isinstance(part, str) or part not in model.model_fields:
            return None
        annotation = model.model_fields[part].annotation
        model = annotation if isinstance(annotation, type) and issubclass(annotation, BaseModel) else None
    return model.model_fields if model is not None else None


def _unknown_key_hint(model: type[BaseModel] | None, loc: tuple) -> str:
    if not loc:
        return ""
    key, parent = str(loc[-1]), tuple(loc[:-1])
    if not parent and key in HIGHWAY_ENV_KEYS and model is not None and model.__name__ == "EnvConfig":
        return f" (highway-env's {key} is {HIGHWAY_ENV_KEYS[key]} here)"
    fields = _fields_at(model, parent)
    close = difflib.get_close_matches(key, list(fields), n=1, cutoff=0.6) if fields else []
    return f" (did you mean {'.'.join(map(str, (*parent, close[0])))}?)" if close else ""


def format_validation_error(err: ValidationError, source: str, model: type[BaseModel] | None = None) -> str:
    """One line naming every bad key; ``model`` (the config class validated) lets an unknown key name the key
    it was probably meant to be."""
    lines = []
    for e in err.errors():
        key = ".".join(str(p) for p in e["loc"]) or "(top level)"
        msg = e["msg"].removeprefix("Value error, ")
        field, sep, rest = msg.partition(": ")
        if sep and field.isidentifier() and e["type"] == "value_error":  # "delta: ..." raised by a section
            key, msg = (f"{key}.{field}" if e["loc"] else field), rest
        if e["type"] == "extra_forbidden":
            msg = "unknown key" + _unknown_key_hint(model, tuple(e["loc"]))
        lines.append(f"{key}: {msg}")
    return f"invalid configuration ({source}): " + "; ".join(lines)


# The configs shipped with the package (in the source tree, a link to the repository's configs/).
PACKAGED_CONFIGS = Path(__file__).resolve().parents[1] / "configs"


def config_path(name: str | Path, kind: str) -> Path:
    """A config file: a path as given, or the name of a shipped one of ``kind`` (``agent``, ``env``,
    ``experiments``): ``ddqn`` is ``configs/agent/ddqn.yaml`` of the package, from any folder."""
    path = Path(name)
    if path.exists() or path.suffix in (".yaml", ".yml"):
        return path
    shipped = PACKAGED_CONFIGS / kind / f"{name}.yaml"
    if shipped.exists():
        return shipped
    names = sorted(p.relative_to(PACKAGED_CONFIGS / kind).with_suffix("").as_posix()
                   for p in (PACKAGED_CONFIGS / kind).rglob("*.yaml"))
    hint = ""
    if kind == "agent" and (PACKAGED_CONFIGS / "env" / f"{name}.yaml").exists():
        # an env config (a road and its traffic) where an agent config goes: name the agents that train there
        there = [n for n in names
                 if f"config: ../env/{name}.yaml" in (PACKAGED_CONFIGS / kind / f"{n}.yaml").read_text()]
        hint = (f"; {name} is an env config (a road and its traffic), not an agent: train there with "
                + (f"--config {' or --config '.join(there)}" if there else
                   f"an agent YAML of yours whose env: config: names {name}"))
    close = difflib.get_close_matches(str(name), names, n=1, cutoff=0.7)
    if close and not hint:
        hint = f"; did you mean {close[0]}?"
    raise ConfigError(f"{name!r} is neither a config file nor a shipped {kind} config ({', '.join(names)}){hint}")


class _UniqueKeyLoader(yaml.SafeLoader):
    """yaml.safe_load, except that a key given twice in one mapping is an error, not the last one winning."""

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            if key in seen:
                raise yaml.constructor.ConstructorError(None, None, f"the key {key!r} is given twice",
                                                        key_node.start_mark)
            seen.add(key)
        return super().construct_mapping(node, deep=deep)


def parse_yaml(text: str, source: str) -> Any:
    """YAML text as Python values; an error names ``source`` and the line, never a bare parser traceback
    (unsafe tags such as ``!!python/object`` are refused, not executed)."""
    try:
        return yaml.load(text, Loader=_UniqueKeyLoader)
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f" line {mark.line + 1}, column {mark.column + 1}:" if mark else ""
        problem = getattr(err, "problem", None) or str(err)
        raise ConfigError(f"{source}:{where} is not valid YAML: {problem}") from None


def load_yaml(path: str | Path) -> dict[str, Any]:
    """Read a YAML mapping, with errors naming the file (and line, where YAML says it)."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as err:
        raise ConfigError(f"cannot read config file {path}: {err.strerror}") from None
    except UnicodeDecodeError:
        raise ConfigError(f"{path} is not a YAML text file (it is not UTF-8 text)") from None
    data = parse_yaml(text, str(path))
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: expected a mapping of sections at the top level")
    return data
