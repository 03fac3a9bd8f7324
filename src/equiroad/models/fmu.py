"""FMU vehicle models through fmpy (optional extra ``[fmu]``), behind the model protocol.

:class:`FmuModel` wraps an FMI 2 or FMI 3 co-simulation FMU: the excitation and its rate are set
on two input variables, the wheel acceleration read from an output (names configurable),
and each protocol step is one ``doStep``. When the FMU also outputs the wheel's
displacement and velocity (``wheel_outputs``), Virtual RPC uses them for the exact error
integral. :func:`build_quarter_car_fmu` compiles a small linear quarter-car FMU, FMI 2 or
3 (C sources shipped in ``fmu_source/``, FMI headers from fmpy, gcc) for tests and
benchmarks.
"""

from __future__ import annotations

import shutil
import subprocess
import zipfile
from pathlib import Path

from equiroad.dependencies import optional_import
from equiroad.errors import ConfigError, InputError
from equiroad.models.quarter_car import QuarterCar

_SOURCES = Path(__file__).with_name("fmu_source")
_PARAMETER_REFS = {
    "unsprung_mass": 10,
    "sprung_mass": 11,
    "tyre_stiffness": 12,
    "tyre_damping": 13,
    "suspension_stiffness": 14,
    "suspension_damping": 15,
}


def _variables(params: QuarterCar, variable) -> str:
    """The quarter car's variables, each written by ``variable(name, ref, causality,
    variability, start)`` in its FMI version's markup: the road and its rate in, the
    wheel's motion out, the parameters fixed."""
    return (
        variable("h", 0, "input", "continuous", 0.0)
        + variable("hd", 1, "input", "continuous", 0.0)
        + variable("accel_unsprung", 2, "output", "continuous")
        + variable("z_unsprung", 3, "output", "continuous")
        + variable("v_unsprung", 4, "output", "continuous")
        + "".join(
            variable(name, ref, "parameter", "fixed", getattr(params, name))
            for name, ref in _PARAMETER_REFS.items()
        )
    )


def _model_description_fmi3(params: QuarterCar) -> str:
    def variable(name, ref, causality, variability="continuous", start=None):
        start_attr = f' start="{start!r}"' if start is not None else ""
        return (
            f'    <Float64 name="{name}" valueReference="{ref}" causality="{causality}" '
            f'variability="{variability}"{start_attr}/>\n'
        )

    variables = (
        '    <Float64 name="time" valueReference="999" causality="independent" '
        'variability="continuous"/>\n' + _variables(params, variable)
    )
    return (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        '<fmiModelDescription fmiVersion="3.0" modelName="QuarterCar" '
        'instantiationToken="{equiroad-quarter-car-3}">\n'
        '  <CoSimulation modelIdentifier="QuarterCar" '
        'canHandleVariableCommunicationStepSize="true" canGetAndSetFMUState="true"/>\n'
        f"  <ModelVariables>\n{variables}  </ModelVariables>\n"
        "  <ModelStructure>\n"
        '    <Output valueReference="2"/>\n    <Output valueReference="3"/>\n'
        '    <Output valueReference="4"/>\n'
        "  </ModelStructure>\n</fmiModelDescription>\n"
    )


def _model_description(params: QuarterCar) -> str:
    def variable(name, ref, causality, variability, start=None):
        start_attr = f' start="{start!r}"' if start is not None else ""
        initial = ' initial="exact"' if causality == "parameter" else ""
        return (
            f'    <ScalarVariable name="{name}" valueReference="{ref}" causality="{causality}" '
            f'variability="{variability}"{initial}><Real{start_attr}/></ScalarVariable>\n'
        )

    variables = _variables(params, variable)
    return (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        '<fmiModelDescription fmiVersion="2.0" modelName="QuarterCar" '
        'guid="{equiroad-quarter-car-1}" numberOfEventIndicators="0">\n'
        '  <CoSimulation modelIdentifier="QuarterCar" '
        'canHandleVariableCommunicationStepSize="true" canGetAndSetFMUstate="true"/>\n'
        f"  <ModelVariables>\n{variables}  </ModelVariables>\n"
        "  <ModelStructure>\n    <Outputs>\n"
        '      <Unknown index="3"/>\n      <Unknown index="4"/>\n      <Unknown index="5"/>\n'
        "    </Outputs>\n  </ModelStructure>\n</fmiModelDescription>\n"
    )


def build_quarter_car_fmu(
    folder: str | Path, params: QuarterCar | None = None, fmi_version: int = 2
) -> Path:
    """Compile the reference quarter-car FMU (FMI 2 or 3 co-simulation) into ``folder``.

    Needs gcc and fmpy (for the FMI headers). Returns the path of ``QuarterCar.fmu``.

    Parameters
    ----------
    folder : str or Path
        Output folder.
    params : QuarterCar, optional
        Model parameters; the paper's car by default.
    fmi_version : int
        2 or 3.
    """
    if fmi_version not in (2, 3):
        raise InputError(f"fmi_version must be 2 or 3, got {fmi_version!r}")
    params = QuarterCar.paper() if params is None else params
    fmpy = optional_import("fmpy", "fmu", "building an FMU")
    if shutil.which("gcc") is None:
        raise InputError("building an FMU needs gcc")
    headers = Path(str(fmpy.__file__)).parent / "c-code"
    work = Path(folder) / f"QuarterCar{fmi_version}"
    binaries = work / "binaries" / ("x86_64-linux" if fmi_version == 3 else "linux64")
    binaries.mkdir(parents=True, exist_ok=True)
    subprocess.run(
        ["gcc", "-O2", "-shared", "-fPIC", f"-I{headers}", f"-I{_SOURCES}", "-o",
         str(binaries / "QuarterCar.so"), str(_SOURCES / f"quarter_car_fmi{fmi_version}.c"),
         "-lm"],
        check=True, capture_output=True,
    )  # fmt: skip
    describe = _model_description_fmi3 if fmi_version == 3 else _model_description
    (work / "modelDescription.xml").write_text(describe(params))
    fmu = Path(folder) / f"QuarterCar{fmi_version}.fmu"
    with zipfile.ZipFile(fmu, "w") as archive:
        for path in work.rglob("*"):
            if path.is_file():
                archive.write(path, path.relative_to(work))
    return fmu


class FmuModel:
    """A co-simulation FMU as a vehicle model (the protocol of :mod:`equiroad.models.protocol`).

    Parameters
    ----------
    path : str or Path
        The ``.fmu`` file.
    inputs : (str, str)
        Names of the excitation (m) and excitation-rate (m/s) input variables.
    output : str
        Name of the wheel-acceleration output (m/s^2).
    wheel_outputs : (str, str) or None
        Names of the wheel displacement and velocity outputs, if the FMU has them.
    """

    def __init__(
        self,
        path: str | Path,
        inputs: tuple[str, str] = ("h", "hd"),
        output: str = "accel_unsprung",
        wheel_outputs: tuple[str, str] | None = ("z_unsprung", "v_unsprung"),
    ):
        optional_import("fmpy", "fmu", "FMU models")
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Slave
        from fmpy.fmi3 import FMU3Slave

        p = Path(path)
        if not p.is_file():
            raise InputError(f"{p}: no such FMU")
        try:
            description = read_model_description(str(p))
        except Exception as exc:  # fmpy raises several kinds for a bad archive
            raise InputError(f"{p}: not a readable FMU ({exc})") from None
        if description.coSimulation is None:
            raise InputError(f"{p}: not a co-simulation FMU")
        refs = {v.name: v.valueReference for v in description.modelVariables}
        wanted = [*inputs, output, *(wheel_outputs or ())]
        missing = [name for name in wanted if name not in refs]
        if missing:
            raise ConfigError(
                f"{p}: no variable {missing[0]!r} (variables: {', '.join(sorted(refs))})"
            )
        # start values of the parameters, applied at each initialisation (as a
        # simulation tool would; fmpy's low-level slave does not do it by itself)
        self._starts = [
            (v.valueReference, float(v.start))
            for v in description.modelVariables
            if v.causality == "parameter" and v.type in ("Real", "Float64") and v.start is not None
        ]
        self._inputs = [refs[inputs[0]], refs[inputs[1]]]
        self._output = [refs[output]]
        self._wheel = [refs[n] for n in wheel_outputs] if wheel_outputs else None
        self._unzipped = extract(str(p))
        self.fmi_version = 3 if description.fmiVersion.startswith("3") else 2
        slave = FMU3Slave if self.fmi_version == 3 else FMU2Slave
        token = description.instantiationToken if self.fmi_version == 3 else description.guid
        self._fmu = slave(
            guid=token,
            unzipDirectory=self._unzipped,
            modelIdentifier=description.coSimulation.modelIdentifier,
            instanceName="equiroad",
        )
        self._fmu.instantiate()
        if self.fmi_version == 3:
            self._set, self._get = self._fmu.setFloat64, self._fmu.getFloat64
        else:
            self._set, self._get = self._fmu.setReal, self._fmu.getReal
        self._time = 0.0
        self._initialise()
        if self._wheel is None:
            self.wheel_motion = None  # type: ignore[method-assign,assignment]  # no wheel outputs: Virtual RPC integrates the error

    def _initialise(self) -> None:
        if self.fmi_version == 2:
            self._fmu.setupExperiment(startTime=0.0)
        if self._starts:
            self._set([r for r, _ in self._starts], [v for _, v in self._starts])
        if self.fmi_version == 3:
            self._fmu.enterInitializationMode(startTime=0.0)
        else:
            self._fmu.enterInitializationMode()
        self._fmu.exitInitializationMode()
        self._time = 0.0

    def reset(self) -> None:
        """Back to rest: ``fmi2Reset`` and a new initialisation."""
        self._fmu.reset()
        self._initialise()

    def step(self, excitation: float, excitation_rate: float, dt: float) -> None:
        """One ``doStep`` of ``dt`` with the inputs set.

        Parameters
        ----------
        excitation : float
            h (m), held over the step.
        excitation_rate : float
            h' (m/s), held over the step.
        dt : float
            Step (s).
        """
        self._set(self._inputs, [excitation, excitation_rate])
        self._fmu.doStep(currentCommunicationPoint=self._time, communicationStepSize=dt)
        self._time += dt

    def accel_unsprung(self, excitation: float, excitation_rate: float) -> float:
        """Set the inputs and read the wheel acceleration.

        Parameters
        ----------
        excitation : float
            h (m).
        excitation_rate : float
            h' (m/s).
        """
        self._set(self._inputs, [excitation, excitation_rate])
        return self._get(self._output)[0]

    def wheel_motion(self) -> tuple[float, float]:
        """Wheel displacement and velocity from the FMU's outputs."""
        z, v = self._get(self._wheel)
        return z, v

    def get_state(self):
        """An FMU state (``fmi2GetFMUstate``) with the communication time."""
        get = self._fmu.getFMUState if self.fmi_version == 3 else self._fmu.getFMUstate
        return (get(), self._time)

    def set_state(self, state) -> None:
        """Restore a state from :meth:`get_state`.

        Parameters
        ----------
        state : object
            A state from :meth:`get_state`.
        """
        put = self._fmu.setFMUState if self.fmi_version == 3 else self._fmu.setFMUstate
        put(state[0])
        self._time = state[1]

    def close(self) -> None:
        """Terminate and free the FMU instance."""
        try:
            self._fmu.terminate()
            self._fmu.freeInstance()
        finally:
            shutil.rmtree(self._unzipped, ignore_errors=True)

    def __del__(self):  # pragma: no cover - best effort
        try:
            self.close()
        except Exception:
            pass


__all__ = ["FmuModel", "build_quarter_car_fmu"]
