"""The controller node's parameters: a misspelled one is one line and exit 2."""

import pytest

from fb_common import cli


def test_the_controller_exits_2_with_one_line_for_a_misspelled_parameter(capsys, monkeypatch):
    from fb_controller.nodes import controller

    monkeypatch.delenv(cli.DEBUG_VARIABLE, raising=False)
    with pytest.raises(SystemExit) as caught:
        controller.main(["controller", "--ros-args", "-p", "genome_fle:=g.yaml"])
    assert caught.value.code == 2
    assert capsys.readouterr().err == (
        "controller: error: parameter genome_fle:='g.yaml' is not a parameter of node "
        "/controller (did you mean genome_file?); allowed: base_frame, genome_file, rover_file, "
        "start_type_description_service, use_sim_time\n"
    )


# --- one line instead of a traceback -----------------------------------------------------------
