"""ROS 2 nodes of walking_mpc; the only part of the package (with ``tools``) importing rclpy."""


def spin_node(factory, args=None) -> None:
    """
    Run a node until shutdown, in the Jazzy form.

    ``rclpy.init``, then spin; Ctrl-C and an external shutdown end it quietly; the node is
    destroyed and rclpy shut down in every case.

    :param factory: Callable returning the node (its class).
    :param args: ROS command-line arguments (default ``sys.argv``).
    """
    import rclpy
    from rclpy.executors import ExternalShutdownException
    rclpy.init(args=args)
    node = None
    try:
        node = factory()
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
