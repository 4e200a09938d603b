"""The step-budget monitor does not keep its Simulator alive."""

import gc
import weakref

from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, Integrator

from drake_tail.drake.step_budget import budget_monitor


def test_monitor_does_not_keep_the_simulator_alive():
    # A Diagram of C++ systems only (pydrake keeps Diagrams with Python LeafSystems alive on
    # its own): with the monitor set and run, dropping the Simulator frees it and its Diagram.
    builder = DiagramBuilder()
    source = builder.AddSystem(ConstantVectorSource([1.0]))
    integrator = builder.AddSystem(Integrator(1))
    builder.Connect(source.get_output_port(), integrator.get_input_port())
    diagram = builder.Build()
    simulator = Simulator(diagram)
    record = {}
    simulator.set_monitor(budget_monitor(simulator, diagram, t_final=0.1, record=record))
    simulator.AdvanceTo(0.1)
    assert record["steps"] > 0 and record["over"] is None
    alive = (weakref.ref(simulator), weakref.ref(diagram))
    del simulator, diagram, builder, source, integrator
    gc.collect()
    assert [ref() is None for ref in alive] == [True, True]
