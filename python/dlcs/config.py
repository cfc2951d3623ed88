"""Configs as plain dataclasses that load from and save to TOML / JSON.

The Rust crates own the schema, the defaults and the validation; the dataclasses here mirror them
(generated into :mod:`dlcs._schema` by ``scripts/gen_config.py``, and checked against Rust by a
test). Loading goes through Rust, so a bad value raises :class:`dlcs.ConfigError` (a
``ValueError``) with exactly the message the Rust core gives, naming the field, e.g.
``config field 'lcs.l1.ga.p_mut' = 1.5: expected a probability in [0, 1]``. A file gives only the
fields it changes; the rest keep their defaults, and an unknown key is an error::

    cfg = ExperimentConfig.from_toml("my.toml")
    cfg.schedule.phase_length = 20_000
    cfg.to_toml("out/config.toml")
"""

from ._config_base import from_dict, load_toml, save_toml, to_dict, validate
from ._schema import *  # noqa: F403
from ._schema import ExperimentConfig, LcsConfig, WorldConfig

__all__ = [
    "ExperimentConfig",
    "LcsConfig",
    "WorldConfig",
    "from_dict",
    "load_toml",
    "save_toml",
    "to_dict",
    "validate",
]
