"""Thin Drake LeafSystems over :mod:`drake_coop.math` (all AutoDiffXd-convertible)."""
