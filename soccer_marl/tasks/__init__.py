"""Tasks: the game logic of racing, dribbling and the soccer game, apart from any RL library's
API."""

from soccer_marl.tasks.base import Judgement, RenderConfig, Task, TaskConfig
from soccer_marl.tasks.dribble import DribbleConfig, DribbleTask
from soccer_marl.tasks.game import GameConfig, GameTask
from soccer_marl.tasks.observations import ObservationLayout
from soccer_marl.tasks.racing import RacingConfig, RacingTask

#: Task name -> (task class, its config class): the one list of tasks.
TASKS: dict[str, tuple[type[Task], type[TaskConfig]]] = {
    task.name: (task, config) for task, config in ((RacingTask, RacingConfig),
                                                   (DribbleTask, DribbleConfig),
                                                   (GameTask, GameConfig))}
#: The tasks' names, in order.
TASK_NAMES: tuple[str, ...] = tuple(TASKS)
#: The observation a 1v1 player of each task sees (what a policy file is checked against).
POLICY_LAYOUTS: dict[str, ObservationLayout] = {name: task.layout
                                                for name, (task, _) in TASKS.items()}
#: The values of each task's action: a walking request, in the game a kick beside it.
ACTION_SIZES: dict[str, int] = {name: task.action_size for name, (task, _) in TASKS.items()}

__all__ = ["ACTION_SIZES", "POLICY_LAYOUTS", "TASKS", "TASK_NAMES", "DribbleConfig",
           "DribbleTask", "GameConfig", "GameTask", "Judgement", "RacingConfig", "RacingTask",
           "RenderConfig", "Task", "TaskConfig"]
