"""waiterbt: behaviour trees in YAML for an omnidirectional waiter robot."""

__version__ = "0.1.0"
