"""Synthetic spins and whole sorties rendered with exact ground truth."""
