"""The pilot's wait in tests/conftest.py (a callback only to the busy widgets) still waits for
everything queued and in hand, as Textual's own does: a key handled in steps, a message queue."""

from __future__ import annotations

import asyncio

from textual.app import App, ComposeResult
from textual.message import Message
from textual.widgets import Static


class Slow(Message):
    pass


class Worker(Static):
    """Handles ``Slow`` in two steps, the second after ``release`` is set."""

    def __init__(self) -> None:
        super().__init__("idle", id="worker")
        self.release = asyncio.Event()
        self.handled = 0

    async def on_slow(self, message: Slow) -> None:
        await self.release.wait()
        self.handled += 1


class Small(App[None]):
    def compose(self) -> ComposeResult:
        yield Static("a")
        yield Worker()
        yield Static("b")


async def test_the_wait_lasts_while_a_message_is_being_handled():
    async with Small().run_test() as pilot:
        worker = pilot.app.query_one(Worker)
        await pilot.pause()
        worker.post_message(Slow())
        await asyncio.sleep(0.05)  # the worker takes it and waits inside its handler
        assert not worker._message_queue.values, "the message is in hand, not queued"
        waiting = asyncio.ensure_future(pilot._wait_for_screen())
        await asyncio.sleep(0.1)
        assert not waiting.done() and worker.handled == 0
        worker.release.set()
        await asyncio.wait_for(waiting, 5)
        assert worker.handled == 1


async def test_the_wait_lasts_until_queued_messages_are_handled():
    async with Small().run_test() as pilot:
        worker = pilot.app.query_one(Worker)
        await pilot.pause()
        worker.release.set()
        for _ in range(3):
            worker.post_message(Slow())
        assert len(worker._message_queue.values) == 3
        await pilot._wait_for_screen()
        assert worker.handled == 3


async def test_an_idle_screen_gets_no_callback_and_the_wait_ends_at_once():
    async with Small().run_test(message_hook=(seen := []).append) as pilot:
        await pilot.pause()
        seen.clear()
        assert await pilot._wait_for_screen()
        assert not [m for m in seen if type(m).__name__ == "Callback"]


async def test_an_ended_apps_style_caches_are_freed_once_textuals_cache_is_emptied(request):
    # tests/conftest.py empties StylesCache.get_inner_outer after each test: an lru_cache on a
    # method, it keeps every widget's StylesCache it was called with (Textualize/textual#6665),
    # and each full collection walked them. Fails if the emptying does nothing.
    import gc
    import weakref

    tests_conftest = next(plugin for plugin in request.config.pluginmanager.get_plugins()
                          if str(getattr(plugin, "__file__", "")).endswith("tests/conftest.py"))
    empty_textual_style_cache = tests_conftest.empty_textual_style_cache

    async def run() -> list[weakref.ref]:  # in a task: its context (Textual's active_app) ends with it
        async with Small().run_test() as pilot:
            await pilot.pause()
            return [weakref.ref(widget._styles_cache) for widget in pilot.app.query(Static)]

    caches = await asyncio.create_task(run())
    gc.collect()
    assert any(ref() is not None for ref in caches), "Textual no longer keeps them: drop the emptying"
    empty_textual_style_cache()
    gc.collect()
    assert all(ref() is None for ref in caches)


def test_the_workers_imports_are_frozen_out_of_the_collectors_walks():
    import gc

    assert gc.get_freeze_count() > 10_000
