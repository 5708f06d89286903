"""Closed loop: the verified supervisor drives the vehicle simulations."""
