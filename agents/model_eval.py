"""Deprecated path: trained models for the evaluation are ``agents.evaluation.models``; its
names (and the old private spellings) stay importable from here."""

from .evaluation.models import (  # noqa: F401
    ALGOS,
    PHYSICS_KEYS,
    PROTOCOL_KEYS,
    EvalError,
    _complete,
    _config_key,
    _run_dir,
    _seed,
    agent_kwargs,
    check_model_file,
    check_spaces,
    env_class,
    evaluate_model,
    find_models,
    load_model,
    load_run_config,
    physics_identity,
    physics_kwargs,
    resolve_model_path,
    run_design,
    untrained_sac,
)

_load_config = load_run_config
_resolve_model_path = resolve_model_path
_check_spaces = check_spaces
_untrained_sac = untrained_sac
