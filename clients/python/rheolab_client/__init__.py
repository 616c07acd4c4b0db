"""A Python client of rheolab, the virtual rheometer's REST service.

    from rheolab_client import Lab
    lab = Lab("http://127.0.0.1:8080", token=None)
    sweep = lab.submit_sweep(base_spec, axes={"drive.strain_amplitude": [0.01, 0.1, 1]}, name="gel")
    sweep.wait()
    df = sweep.moduli()   # units in the column names, as the server's CSV has them

Every operation of the service's contract has a method: see ``OPERATIONS``.
"""

from .client import Calibration, Dataset, FlowCurve, Lab, RheolabError, Run, Sweep
from .contract import FIELDS_READ, OPERATIONS

__all__ = ["Calibration", "Dataset", "FIELDS_READ", "FlowCurve", "Lab", "OPERATIONS", "RheolabError", "Run", "Sweep"]
