"""Recording a session as a ROS 2 bag (MCAP storage): ``bag`` writes, ``recorder`` taps the link."""
