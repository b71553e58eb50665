"""The fetch-can demo as one function on the simulator: the benchmark's and the unit tests' entry."""
import logging
from dataclasses import dataclass, field

from ..coverage import coverage_waypoints
from ..package_paths import data_path
from ..localisation.completion import class_shapes
from ..localisation.pipeline import Localiser
from ..semantic_map.perception import Perception
from ..semantic_map.semantic_map import SemanticMap
from ..sim.simulator import SimConfig, Simulator
from .executor import TaskExecutor
from .fetch_actions import FetchActions
from .graph import build_graph
from .pddl_reader import load_pddl
from .planner import Planner
from .sim_robot import SimRobot

LOG = logging.getLogger(__name__)
TASKS_DIR = data_path("config", "tasks")
CAN, TABLE = "georgia-coffee-can", "room73b2-karimoku-table"


def fetch_can_problem(domain=None, problem=None):
    return load_pddl(domain or TASKS_DIR / "fetch_can_domain.pddl", problem or TASKS_DIR / "fetch_can_problem.pddl")


@dataclass
class FetchResult:
    succeeded: bool  # the can stands on the real table and the executor reached the goal
    status: str
    message: str
    sim_time: float
    failed_actions: list = field(default_factory=list)
    steps: list = field(default_factory=list)
    semantic_map: object = None  # the map at the end, to compare with the real world
    spot_errors: list = field(default_factory=list)  # sim.manipulation.SpotError per manipulation tried
    misfits: dict = field(default_factory=dict)  # detections dropped for not fitting their class, by reason


def run_fetch_can(annotated, real, profile, mode="semantic", segmenter=None, labels="model", graph=None,
                  width=320, height=240, seed=0, max_sim_time=900.0, proba_threshold=0.0, world_localisation=True):
    """Run the task once in the simulator; `real` is the world the robot actually lives in.
    `world_localisation`: see SimConfig (it matters only for a robot without map localisation)."""
    problem = fetch_can_problem()
    graph = graph or build_graph(problem, Planner())
    sim = Simulator(real, profile, SimConfig(width=width, height=height, seed=seed,
                                             world_localisation=world_localisation))
    semantic_map = SemanticMap(annotated)
    localiser = Localiser(class_shapes(annotated), label_count=len(annotated.classes))
    perception = Perception(semantic_map, localiser, sim.camera, segmenter if labels == "model" else None,
                            proba_threshold=proba_threshold)
    robot = SimRobot(sim, perception, labels=labels)
    places = coverage_waypoints(annotated, step=1.0)
    actions = FetchActions(robot, semantic_map, mode, look_places=places)
    executor = TaskExecutor(graph, actions.table(), default_timeout=600.0, max_retries=1)

    def out_of_time(node, action):
        if sim.time > max_sim_time:
            executor.preempt()
    executor.hooks.before_run = out_of_time
    outcome = executor.run()
    can = sim.world.object(CAN) if any(o.name == CAN for o in sim.world.objects) else None
    on_table = can is not None and can.parent == TABLE
    succeeded = outcome.status == "succeeded" and on_table
    message = outcome.message if on_table or outcome.status != "succeeded" else "goal reached but the can is not on the table"
    return FetchResult(succeeded, outcome.status, message, sim.time, outcome.failed_actions(),
                       [(s.action[0], s.outcome, s.message) for s in outcome.steps], semantic_map,
                       robot.manipulator.spot_errors, dict(perception.misfits))
