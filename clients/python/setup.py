# pip install .   (standard library only: no dependency; pandas is optional)
from setuptools import setup

setup(
    name="crashpulse-client",
    version="1.0.0",
    description="A client of crashpulsed's HTTP API: simulate, sweep, optimise, calibrate, tests upload, job wait",
    py_modules=["crashpulse_client"],
    python_requires=">=3.8",
    extras_require={"pandas": ["pandas"]},
)
