"""The JSBSim aircraft generator: tables, aerodynamics, FCS, engine, assembly."""
