"""The key list at the bottom: like Textual's Footer, but it wraps onto a second line.

The console has more keys than 80 columns hold on one line; a Footer would hide the rest
off-screen. This bar lists every shown binding (one entry per action, as the active keymap
displays it) and wraps at entry boundaries, so all keys stay visible at any width. Its words
are the bindings' descriptions unless the app says what a key does now (``set_words``).
"""

from __future__ import annotations

from rich.text import Text
from textual.screen import Screen
from textual.widgets import Static

from rmr_tui.render.glyphs import current

KEY_STYLE = "bold"
DESCRIPTION_STYLE = ""
ENTRY_GAP = " "


class KeyBar(Static):
    """``key description`` for each shown binding, wrapped between entries."""

    DEFAULT_CSS = """
    KeyBar {
        height: auto;
        background: $panel;
        color: $text-muted;
    }
    """

    _plain = ""
    _words: dict[str, str] = {}

    def set_words(self, words: dict[str, str]) -> None:
        """Binding id -> what the key does now; rebuilt only when a word changed."""
        if words != self._words:
            self._words = dict(words)
            self._rebuild()

    def on_mount(self) -> None:
        self.screen.bindings_updated_signal.subscribe(self, self._bindings_changed)
        self._rebuild()

    def on_unmount(self) -> None:
        self.screen.bindings_updated_signal.unsubscribe(self)

    def on_resize(self) -> None:
        self._rebuild()

    def _bindings_changed(self, screen: Screen[object]) -> None:
        if self.is_attached and screen is self.screen:
            self._rebuild()

    def entries(self) -> list[tuple[str, str]]:
        """(key as displayed, description) for each shown action, in binding order."""
        seen: set[str] = set()
        out = []
        for _node, binding, enabled, _tooltip in self.screen.active_bindings.values():
            if not binding.show or not enabled or binding.action in seen:
                continue
            seen.add(binding.action)
            words = self._words.get(binding.id or "", binding.description)
            glyphs = current()  # an ASCII terminal gets words for the arrows (render.glyphs)
            out.append((glyphs.translate(self.app.get_key_display(binding)), glyphs.translate(words)))
        return out

    def _rebuild(self) -> None:
        if not self.is_attached:
            return
        width = max(1, self.size.width or self.app.size.width)
        text = Text(no_wrap=True, overflow="crop")
        column = 0
        for key, description in self.entries():
            entry_len = len(key) + 1 + len(description)
            if column and column + len(ENTRY_GAP) + entry_len > width:
                text.append("\n")
                column = 0
            gap = ENTRY_GAP  # also before the first entry: a margin off the screen edge
            text.append(gap)
            text.append(key, KEY_STYLE).append(" ").append(description, DESCRIPTION_STYLE)
            column += len(gap) + entry_len
        self._plain = text.plain
        self.update(text)

    @property
    def text(self) -> str:
        """The bar as plain text (for tests)."""
        return self._plain
