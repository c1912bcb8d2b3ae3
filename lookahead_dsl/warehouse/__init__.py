"""The warehouse compiler: grid, path legs, robot models, plant, spec, supervisor."""

from .grid import grid_graph, rack_passage, shortest_path_dag
from .robots import RobotModel, resume_model, robot_model, robot_models

__all__ = [
    "RobotModel",
    "grid_graph",
    "rack_passage",
    "resume_model",
    "robot_model",
    "robot_models",
    "shortest_path_dag",
]
