"""Tasks: the game logic of racing, dribbling and the soccer game, apart from any RL library's
API."""

from soccer_marl.tasks.base import Judgement, RenderConfig, Task, TaskConfig
from soccer_marl.tasks.dribble import DribbleConfig, DribbleTask
from soccer_marl.tasks.game import GameConfig, GameTask
from soccer_marl.tasks.racing import RacingConfig, RacingTask

#: Task name -> (task class, its config class): the one list of tasks.
TASKS: dict[str, tuple[type[Task], type[TaskConfig]]] = {
    task.name: (task, config) for task, config in ((RacingTask, RacingConfig),
                                                   (DribbleTask, DribbleConfig),
                                                   (GameTask, GameConfig))}
#: The tasks' names, in order.
TASK_NAMES: tuple[str, ...] = tuple(TASKS)

__all__ = ["TASKS", "TASK_NAMES", "DribbleConfig", "DribbleTask", "GameConfig", "GameTask",
           "Judgement", "RacingConfig", "RacingTask", "RenderConfig", "Task", "TaskConfig"]
