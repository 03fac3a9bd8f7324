"""Virtual RPC, the paper's closed loop: the wheel's, other targets' and the whole car's.

The loop (:mod:`.loop`): its shared set-up
(:mod:`.common`), the wheels in lanes (:mod:`.lanes`), any model through the protocol
(:mod:`.protocol`), a model from data (:mod:`.state_space`), the loop's response
(:mod:`.response`), other targets (:mod:`.targets`) and the whole car (:mod:`.vehicle`).

The names of the module this package replaced (``equiroad.methods.vrpc``, now
:mod:`equiroad.methods.vrpc.loop`) are imported from here as before, each on first use.
"""

from equiroad._lazy import lazy_exports

_EXPORTS = {
    "ESTIMATOR": "equiroad.methods.vrpc.loop",
    "LOOPS": "equiroad.methods.vrpc.loop",
    "PAPER_DT": "equiroad.methods.vrpc.loop",
    "PAPER_GAINS": "equiroad.methods.vrpc.loop",
    "VrpcOptions": "equiroad.methods.vrpc.options",
    "check_loop": "equiroad.methods.vrpc.loop",
    "preliminary_excitation": "equiroad.methods.vrpc.loop",
    "virtual_rpc": "equiroad.methods.vrpc.loop",
    "virtual_rpc_batch": "equiroad.methods.vrpc.loop",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
