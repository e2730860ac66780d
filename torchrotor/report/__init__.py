"""The lateral-analysis report: API 617 / API 684 content computed once (content.py), its
unbalance amounts and placements (api617.py), one self-contained HTML page and its JSON (html.py)."""

from .content import LateralReport, lateral_report

__all__ = ["LateralReport", "lateral_report"]
