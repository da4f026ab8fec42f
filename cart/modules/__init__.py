"""CART's learned parts: encoders, fusion, sequence encoder, scorer, and the composed model."""
