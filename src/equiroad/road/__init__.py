"""Road tools: ISO 8608 synthesis and classification, IRI, tyre enveloping."""

from equiroad._lazy import lazy_exports

_EXPORTS = {
    "envelope_lowpass": "equiroad.road.envelope",
    "envelope_moving_average": "equiroad.road.envelope",
    "IriResult": "equiroad.road.iri",
    "international_roughness_index": "equiroad.road.iri",
    "ISO_CLASSES": "equiroad.road.iso8608",
    "Classification": "equiroad.road.iso8608",
    "classify_profile": "equiroad.road.iso8608",
    "gd_of_class": "equiroad.road.iso8608",
    "iso_class_of": "equiroad.road.iso8608",
    "road_excitation": "equiroad.road.iso8608",
    "road_profile": "equiroad.road.iso8608",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
