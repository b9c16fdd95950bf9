"""Omnidirectional camera models, image representation pipeline and the Visual Compass Algorithm (C++17 with Python bindings), camera nodes and the offline toolbox."""
