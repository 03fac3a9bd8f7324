"""Road tools: ISO 8608 synthesis and classification, IRI, tyre enveloping."""

from equiroad.road.envelope import envelope_lowpass, envelope_moving_average
from equiroad.road.iri import IriResult, international_roughness_index
from equiroad.road.iso8608 import (
    ISO_CLASSES,
    Classification,
    classify_profile,
    gd_of_class,
    iso_class_of,
    road_excitation,
    road_profile,
)

__all__ = [
    "ISO_CLASSES",
    "Classification",
    "IriResult",
    "classify_profile",
    "envelope_lowpass",
    "envelope_moving_average",
    "gd_of_class",
    "international_roughness_index",
    "iso_class_of",
    "road_excitation",
    "road_profile",
]
