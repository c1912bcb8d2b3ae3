# The calls the generated EV3 programs make on MicroPython 1.11's uselect.
from typing import Any, List, Tuple

POLLIN: int
POLLOUT: int
POLLERR: int
POLLHUP: int

class poll:
    def register(self, obj: Any, eventmask: int = ...) -> None: ...
    def unregister(self, obj: Any) -> None: ...
    def poll(self, timeout: int = ...) -> List[Tuple[Any, int]]: ...
