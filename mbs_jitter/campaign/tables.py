"""Which ``[campaign]`` table a campaign runs, and reading one from a file of its own.

The table of a campaign is, in this order: a campaign file given by the user
(:func:`read_campaign_file`), the scenario's own ``[campaign]`` table, the built-in
``default_campaign.toml`` (:func:`select_table` decides, and the result says which).
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path

from pydantic import ValidationError

from mbs_jitter.config._table import validation_messages
from mbs_jitter.config.campaign import CampaignConfig
from mbs_jitter.errors import ScenarioError

__all__ = ["DEFAULT_CAMPAIGN", "load_campaign_table", "read_campaign_file", "select_table", "CampaignTable",
           "uncertainty_parameters"]

DEFAULT_CAMPAIGN = Path(__file__).with_name("default_campaign.toml")


def load_campaign_table(path: str | Path) -> CampaignConfig:
    """The ``[campaign]`` table of a TOML file; ScenarioError naming the file, key and line.

    Parameters
    ----------
    path : str or Path
        the TOML file.

    Returns
    -------
    CampaignConfig
        its validated ``[campaign]`` table.

    Raises
    ------
    ScenarioError
        The file cannot be read, is not TOML, has no ``[campaign]`` table or an invalid one.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
        data = tomllib.loads(text)
    except OSError as exc:
        raise ScenarioError(f"{path}: cannot read the campaign file: {exc.strerror or exc}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{path}: not valid TOML: {exc}") from None
    if "campaign" not in data:
        raise ScenarioError(f"{path}: no [campaign] table")
    try:
        return CampaignConfig.model_validate(data["campaign"])
    except ValidationError as exc:
        msgs = validation_messages(exc, where=str(path), text=text, prefix=("campaign",))
        raise ScenarioError("invalid campaign table:\n  " + "\n  ".join(msgs)) from None


@dataclass(frozen=True)
class CampaignTable:
    """A validated ``[campaign]`` table and where it comes from (for the results).

    Attributes
    ----------
    config : CampaignConfig
        the validated table.
    source : str
        where it comes from: a file, the scenario's ``[campaign]`` table or the built-in one.
    """

    config: CampaignConfig
    source: str


def read_campaign_file(path: str | Path) -> CampaignTable:
    """The ``[campaign]`` table of a campaign file (:func:`load_campaign_table`), with its source.

    Parameters
    ----------
    path : str or Path
        the campaign file.

    Returns
    -------
    CampaignTable
        the table, its source the file's path.
    """
    return CampaignTable(load_campaign_table(path), str(path))


def uncertainty_parameters(scenario) -> dict[str, dict]:
    """The scenario's ``[uncertainty]`` box as campaign parameters: each range a uniform distribution.

    ``<appendage>.frequency`` / ``damping`` / ``mass`` (relative r) -> ``appendages.<name>.<kind>_scale``
    over [1 - r, 1 + r]; ``attachment_<x|y|z>`` (absolute a, m) -> ``appendages.<name>.attachment_<x|y|z>_m``
    over [-a, a]; ``hub.mass`` / ``hub.inertia`` -> ``hub.mass_scale`` / ``hub.inertia_scale``; a
    range's LFT ``parameter`` name becomes the ``shared`` name (ranges that share an LFT parameter
    move together); ``tilt = "synchronised"`` -> ``tilt_deg`` over [0, 360], ``"independent"`` ->
    ``tilt_deg.<joint>`` for each revolute joint, ``"fixed"`` -> no tilt.

    Parameters
    ----------
    scenario : Scenario
        a validated scenario.

    Returns
    -------
    dict of str to dict
        each campaign parameter's table (``low``, ``high``, optionally ``shared``).

    Raises
    ------
    ScenarioError
        The scenario has no ``[uncertainty]`` table.
    """
    unc = scenario.uncertainty
    if unc is None:
        raise ScenarioError(f"{scenario.source}: campaign.from_uncertainty = true needs an [uncertainty] table")
    out: dict[str, dict] = {}

    def add(name: str, r, low: float, high: float) -> None:
        out[name] = {"low": low, "high": high, **({"shared": r.parameter} if r.parameter else {})}

    for app, u in unc.appendages.items():
        for kind in ("frequency", "damping", "mass"):
            r = getattr(u, kind)
            if r is not None:
                add(f"appendages.{app}.{kind}_scale", r, 1.0 - r.relative, 1.0 + r.relative)
        for ax in "xyz":
            r = getattr(u, f"attachment_{ax}")
            if r is not None:
                add(f"appendages.{app}.attachment_{ax}_m", r, -r.absolute, r.absolute)
    if unc.hub is not None:
        for kind in ("mass", "inertia"):
            r = getattr(unc.hub, kind)
            if r is not None:
                add(f"hub.{kind}_scale", r, 1.0 - r.relative, 1.0 + r.relative)
    revolute = [n for n, a in scenario.appendages.items() if getattr(a.joint, "tilt_deg", None) is not None]
    if unc.tilt == "synchronised" and revolute:
        out["tilt_deg"] = {"low": 0.0, "high": 360.0}
    elif unc.tilt == "independent":
        out.update({f"tilt_deg.{n}": {"low": 0.0, "high": 360.0} for n in revolute})
    return out


def select_table(scenario, given: CampaignTable | None = None) -> CampaignTable:
    """The table a campaign of ``scenario`` runs: ``given`` (a campaign file), else the scenario's
    ``[campaign]`` table, else the built-in one (its source then says so). A table with
    ``from_uncertainty = true`` gets the scenario's ``[uncertainty]`` box as parameters
    (:func:`uncertainty_parameters`; the table's own parameters of the same names win).

    Parameters
    ----------
    scenario : Scenario
        a validated scenario.
    given : CampaignTable or None, optional
        the table of a campaign file.

    Returns
    -------
    CampaignTable
        the table the campaign runs.

    Raises
    ------
    ScenarioError
        ``from_uncertainty`` without an ``[uncertainty]`` table, or parameters the table refuses.
    """
    if given is not None:
        table = given
    elif scenario.campaign is not None:
        table = CampaignTable(scenario.campaign, f"{scenario.source} [campaign]")
    else:
        table = CampaignTable(load_campaign_table(DEFAULT_CAMPAIGN),
                              f"{DEFAULT_CAMPAIGN} (built-in: the scenario has no [campaign] table)")
    cfg = table.config
    if cfg.from_uncertainty:
        own = {k: v.model_dump(exclude_none=True) for k, v in cfg.parameters.items()}
        box = uncertainty_parameters(scenario)
        try:
            cfg = cfg.with_updates(parameters={**box, **own})
        except ValidationError as exc:
            msgs = validation_messages(exc, where=f"{table.source}: from_uncertainty", prefix=("campaign",))
            raise ScenarioError("; ".join(msgs)) from None
        table = CampaignTable(cfg, table.source)
    return table
