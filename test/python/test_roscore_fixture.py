"""The roscore fixture starts a real master on loopback that a node can talk to."""
import pytest


@pytest.mark.ros
def test_master_is_reachable_and_on_loopback(roscore):
    import rosgraph

    assert roscore.startswith("http://127.0.0.1:")
    master = rosgraph.Master("/probe", master_uri=roscore)
    assert master.is_online()
    assert "/rosout" in [name for name, _ in master.getSystemState()[1]] or master.getPid() > 0


@pytest.mark.ros
def test_rospy_topic_round_trip(rospy_node):
    from std_msgs.msg import String

    rospy = rospy_node
    got = []
    sub = rospy.Subscriber("/orchard_fixture_echo", String, lambda m: got.append(m.data))
    pub = rospy.Publisher("/orchard_fixture_echo", String, queue_size=1, latch=True)
    pub.publish(String(data="ping"))
    deadline = rospy.get_time() + 10.0
    while not got and rospy.get_time() < deadline:
        rospy.sleep(0.05)
    sub.unregister()
    pub.unregister()
    assert got == ["ping"]
