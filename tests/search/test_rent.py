"""rent_or_buy: the cheap function until the rent is spent, then the fast one."""
import time

from ocplan.search.rent import rent_or_buy


class Recorder:
    def __init__(self, name, delay=0.0):
        self.name, self.delay, self.calls = name, delay, 0

    def __call__(self, x):
        self.calls += 1
        if self.delay:
            time.sleep(self.delay)
        return (self.name, x)


def test_buy_at_once_returns_the_fast_function_itself():
    fast = Recorder("fast")
    assert rent_or_buy(lambda: Recorder("cheap"), lambda: fast, rent=1.0, compile_after=0) is fast


def test_buy_after_a_number_of_calls():
    cheap, fast = Recorder("cheap"), Recorder("fast")
    bought = []
    f = rent_or_buy(lambda: cheap, lambda: bought.append(1) or fast, rent=1e9, compile_after=3)
    assert [f(i)[0] for i in range(6)] == ["cheap"] * 3 + ["fast"] * 3
    assert bought == [1]


def test_rent_spent_then_fast():
    cheap, fast = Recorder("cheap"), Recorder("fast")
    f = rent_or_buy(lambda: cheap, lambda: fast, rent=0.0)
    assert [f(i) for i in range(3)] == [("cheap", 0), ("fast", 1), ("fast", 2)]


def test_rent_never_spent_never_buys():
    def buy():
        raise AssertionError("bought")

    f = rent_or_buy(lambda: Recorder("cheap"), buy, rent=float("inf"))
    assert all(f(i) == ("cheap", i) for i in range(100))


def test_calibration_keeps_the_faster():
    # The fast function really is faster: kept after the calibration calls.
    cheap, fast = Recorder("cheap", delay=0.002), Recorder("fast")
    f = rent_or_buy(lambda: cheap, lambda: fast, rent=0.0, calibrate=3)
    answers = [f(i)[0] for i in range(7)]
    assert answers == ["cheap"] * 4 + ["fast"] * 3  # rent call + 3 calibrating, both run
    assert fast.calls == 3 + 3
    # The "fast" one is slower after all: back to the cheap one for good.
    cheap, slow = Recorder("cheap"), Recorder("slow", delay=0.002)
    f = rent_or_buy(lambda: cheap, lambda: slow, rent=0.0, calibrate=3)
    assert [f(i)[0] for i in range(7)] == ["cheap"] * 7
    assert slow.calls == 3


def test_a_memo_key_chosen_before_answers_at_once():
    from ocplan.search import rent

    key = ("test_rent", object())  # unique to this test
    fast = Recorder("fast")
    f = rent_or_buy(lambda: Recorder("cheap"), lambda: fast, rent=0.0, memo=key)
    assert [f(i)[0] for i in range(3)] == ["cheap", "fast", "fast"]

    def never():
        raise AssertionError("made or bought again")

    # An equal key: the function chosen before, with neither rent nor calibration.
    assert rent_or_buy(never, never, rent=1e9, calibrate=3, memo=key) is fast
    # The cheap function chosen by calibration is remembered the same way.
    key2 = ("test_rent", object())
    cheap, slow = Recorder("cheap"), Recorder("slow", delay=0.002)
    f = rent_or_buy(lambda: cheap, lambda: slow, rent=0.0, calibrate=2, memo=key2)
    [f(i) for i in range(5)]
    assert rent_or_buy(never, never, rent=0.0, memo=key2) is cheap
    # Until a choice is made nothing is remembered; only the last few keys are kept.
    rent_or_buy(lambda: Recorder("cheap"), never, rent=1e9, memo=("test_rent", "pending"))
    assert ("test_rent", "pending") not in rent._CHOSEN
    for i in range(rent._CHOSEN_SIZE):
        rent_or_buy(lambda: Recorder("cheap"), lambda: fast, rent=0.0, memo=("test_rent", i))(0)
    assert key not in rent._CHOSEN and key2 not in rent._CHOSEN


def test_nothing_is_bought_that_would_be_built_past_the_search_deadline():
    """A compilation cannot be interrupted: with the running search's deadline
    closer than the build (about the rent), the cheap function answers on."""
    import math

    from ocplan.search.budget import Budget
    from ocplan.search.rent import set_deadline

    def answers(time_limit):
        Budget(time_limit=time_limit)  # the running search's deadline
        bought = []
        f = rent_or_buy(lambda: Recorder("cheap", delay=0.002),
                        lambda: bought.append(1) or Recorder("fast"), rent=0.05)
        return [f(i)[0] for i in range(60)], bought

    try:
        names, bought = answers(None)  # no limit: bought once 50 ms are spent
        assert names[-1] == "fast" and bought == [1]
        names, bought = answers(0.06)  # the build would end past the deadline
        assert set(names) == {"cheap"} and bought == []
    finally:
        set_deadline(math.inf)
