"""Tasks: the game logic of racing and dribbling, apart from any RL library's API."""

from soccer_marl.tasks.base import Judgement, RenderConfig, Task, TaskConfig
from soccer_marl.tasks.dribble import DribbleConfig, DribbleTask
from soccer_marl.tasks.racing import RacingConfig, RacingTask

#: Task name -> (task class, its config class).
TASKS: dict[str, tuple[type[Task], type[TaskConfig]]] = {
    "racing": (RacingTask, RacingConfig),
    "dribble": (DribbleTask, DribbleConfig),
}

__all__ = ["TASKS", "DribbleConfig", "DribbleTask", "Judgement", "RacingConfig", "RacingTask",
           "RenderConfig", "Task", "TaskConfig"]
