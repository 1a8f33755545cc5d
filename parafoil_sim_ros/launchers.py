"""The console scripts (setup.py's entry points): each imports its tool's module only when it runs,
so Ctrl-C during a slow start-up (rclpy, numba, the model) ends it quietly."""
import importlib
import signal


def _launcher(module):
    def run():
        # Ctrl-C during start-up, before StopRequest, has nothing to close yet. It is raised as usual,
        # and remembered: landing inside a compiled extension's initialisation, it surfaces as that
        # import's ImportError, which then ends as quietly as the interrupt (numba's own import is
        # guarded in model/compiled.py, since numba also prints it).
        interrupted = []

        def on_interrupt(_signum, _frame):
            interrupted.append(True)
            raise KeyboardInterrupt

        previous = signal.signal(signal.SIGINT, on_interrupt)
        try:
            return importlib.import_module(module).main()
        except KeyboardInterrupt:
            return 130
        except ImportError:
            if interrupted:
                return 130
            raise
        finally:
            signal.signal(signal.SIGINT, previous)
    run.__doc__ = f"The console script of {module}."
    return run


sim = _launcher("parafoil_sim_ros.node.sim_node")
sim_run = _launcher("parafoil_sim_ros.tools.run_scenario")
sim_batch = _launcher("parafoil_sim_ros.tools.batch")
console = _launcher("parafoil_sim_ros.stations.console")
instructor = _launcher("parafoil_sim_ros.stations.instructor")
report = _launcher("parafoil_sim_ros.bags.report")
bag_recover = _launcher("parafoil_sim_ros.bags.recover")
replay = _launcher("parafoil_sim_ros.bags.replay")
resim = _launcher("parafoil_sim_ros.bags.resim")
plot = _launcher("parafoil_sim_ros.bags.plot")
identify = _launcher("parafoil_sim_ros.tools.identify")
trainer = _launcher("parafoil_sim_ros.stations.trainer_server")
