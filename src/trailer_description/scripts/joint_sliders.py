#!/usr/bin/python3
"""Joint sliders for display.launch: Debian's joint_state_publisher_gui, made to run.

Debian 12's joint_state_publisher_gui 1.15.1 fails at start under Python 3.10+ (PyQt5 no
longer accepts a float in QSlider.setValue: "TypeError: setValue(self, a0: int): argument 1 has
unexpected type 'float'"). This wrapper gives the GUI module a QSlider that rounds the value,
then starts the GUI as /usr/lib/joint_state_publisher_gui/joint_state_publisher_gui does. All
of joint_state_publisher's parameters (zeros, rate, ...) work as documented. Without the GUI
package, or without a display, it falls back to the plain joint_state_publisher (no sliders,
the joints at their `zeros`).
"""

import os
import signal
import sys
import threading

import rospy


def run_plain(reason):
    import joint_state_publisher
    rospy.logwarn("joint_sliders: %s; publishing fixed joint states (no sliders)", reason)
    joint_state_publisher.JointStatePublisher().loop()


def main():
    if {"-h", "--help"} & set(rospy.myargv(sys.argv)[1:]):
        sys.stdout.write(__doc__)
        return 0
    rospy.init_node("joint_state_publisher")
    if not os.environ.get("DISPLAY"):
        return run_plain("no DISPLAY")
    try:
        import joint_state_publisher
        import joint_state_publisher_gui
        from python_qt_binding.QtWidgets import QApplication, QSlider
    except ImportError as e:
        return run_plain("joint_state_publisher_gui is not installed (%s)" % e)

    class IntSlider(QSlider):
        def setValue(self, value):  # noqa: N802 (Qt's name)
            super().setValue(int(round(value)))

    joint_state_publisher_gui.QSlider = IntSlider
    app = QApplication(sys.argv)
    app.setApplicationDisplayName("Joint State Publisher")
    gui = joint_state_publisher_gui.JointStatePublisherGui(
        "Node: " + rospy.get_name(), joint_state_publisher.JointStatePublisher(),
        joint_state_publisher.get_param("num_rows", 0))
    gui.show()
    gui.sliderUpdateTrigger.emit()
    threading.Thread(target=gui.jsp.loop, daemon=True).start()
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    sys.exit(app.exec_())


if __name__ == "__main__":
    try:
        main()
    except rospy.ROSInterruptException:
        pass
