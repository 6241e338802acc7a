"""The lab's scheduling: the proximity detector and the event-driven scheduler over the plan."""
