"""lookat.spaces: the spaces' table as `lookat spaces` prints it, and encode / decode through each space's IK."""
import numpy as np
import pytest

import lookat


def test_the_seven_spaces_and_their_sizes():
    spaces = lookat.spaces.all()
    assert [s.name for s in spaces] == ["C", "E_E", "E_Q", "E_AA", "L_E", "L_Q", "L_AA"]
    assert [s.dim for s in spaces] == [17, 13, 15, 15, 10, 11, 11]
    assert lookat.spaces.names()[-2:] == ["M_C", "M_E"]
    le = lookat.spaces.by_name("L_E")
    assert le.inverse == "Look-At IK" and le.rotation == "euler" and not le.camera_rotation and le.viewpoint_arm
    assert len(le.labels) == le.dim and le.labels[0] == "p_m.x"
    assert repr(le) == "lookat.spaces.Space('L_E', dim=10, inverse=Look-At IK)"
    with pytest.raises(ValueError, match="L_E"):
        lookat.spaces.by_name("L_X")


@pytest.mark.parametrize("name", ["C", "E_E", "E_Q", "E_AA", "L_E", "L_Q", "L_AA", "M_C", "M_E"])
def test_decode_inverts_encode(robot, reachable, name):
    q = reachable[3]
    x = lookat.spaces.encode(name, q)
    assert x.shape == (lookat.spaces.by_name(name).dim,)
    q_back, status = lookat.spaces.decode(name, x, q_now=robot.home if name[0] != "M" else q)
    assert status == "converged"
    np.testing.assert_allclose(lookat.spaces.encode(name, q_back), x, atol=2e-3)


def test_a_space_object_or_its_name(robot):
    space = lookat.spaces.by_name("E_Q")
    np.testing.assert_array_equal(lookat.spaces.encode(space, robot.home), lookat.spaces.encode("E_Q", robot.home))
    with pytest.raises(ValueError, match=r"x must be a float64 array of shape \(15,\)"):
        lookat.spaces.decode(space, np.zeros(10), robot.home)
