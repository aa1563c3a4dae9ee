// Host tests of the STM32F405 bxCAN driver (firmware/port/stm32f405/can_bxcan.c) against RAM blocks
// standing in for the peripheral registers (STM32_REGS_FAKE). They check what the driver WRITES: bit
// timing (decoded back to a bit rate and sample point), acceptance filters for the DBC IDs, mailbox
// loading, the software TX queue, bus-off flushing and the RX path. Hardware side effects are modelled
// only as far as a register keeps the last value written.
#include <gtest/gtest.h>

#include <cstring>

#include "can_bxcan.h"
#include "seat_protocol.h"
#include "stm32f4_regs.h"

extern "C" {
rcc_regs_t stm32_fake_rcc;
gpio_regs_t stm32_fake_gpiob;
can_regs_t stm32_fake_can1;
nvic_regs_t stm32_fake_nvic;
}

namespace {

void reset_regs() {
  std::memset(const_cast<rcc_regs_t *>(&stm32_fake_rcc), 0, sizeof stm32_fake_rcc);
  std::memset(const_cast<gpio_regs_t *>(&stm32_fake_gpiob), 0, sizeof stm32_fake_gpiob);
  std::memset(const_cast<can_regs_t *>(&stm32_fake_can1), 0, sizeof stm32_fake_can1);
}

struct BitTiming {
  double bitrate, sample_point;
  unsigned sjw;
};

BitTiming decode_btr(uint32_t btr, double apb1_hz) {  // RM0090 §32.7.7 / §32.9.2 (CAN_BTR)
  const unsigned brp = (btr & 0x3FFu) + 1u, ts1 = ((btr >> 16) & 0xFu) + 1u, ts2 = ((btr >> 20) & 7u) + 1u;
  const unsigned sjw = ((btr >> 24) & 3u) + 1u;
  const unsigned tq = 1u + ts1 + ts2;
  return {apb1_hz / (brp * tq), double(1u + ts1) / tq, sjw};
}

seat_can_frame_t frame(uint32_t id, uint8_t first) {
  seat_can_frame_t f{};
  f.id = id;
  f.len = 8;
  for (int i = 0; i < 8; ++i) f.data[i] = uint8_t(first + i);
  return f;
}

class Bxcan : public ::testing::Test {
 protected:
  void SetUp() override {
    reset_regs();
    const uint32_t ids[] = {SEAT_CAN_ID_SENSOR};
    can_init(BXCAN_1MBIT, ids, 1);
  }
  can_regs_t &can = stm32_fake_can1;
};

}  // namespace

TEST(BxcanTiming, OneMegabitAndFiveHundredKilobitFrom42MHz) {
  for (auto [rate, want] : {std::pair{BXCAN_1MBIT, 1e6}, std::pair{BXCAN_500KBIT, 5e5}}) {
    const BitTiming t = decode_btr(bxcan_btr(rate), 42e6);
    EXPECT_DOUBLE_EQ(t.bitrate, want);
    EXPECT_GE(t.sample_point, 0.75);  // within 75..90 % (CiA 301 recommends 87.5 %)
    EXPECT_LE(t.sample_point, 0.90);
    EXPECT_EQ(t.sjw, 1u);
  }
}

TEST_F(Bxcan, InitConfiguresPinsModeAndFiltersForTheSensorIdOnly) {
  EXPECT_EQ(stm32_fake_rcc.APB1ENR & RCC_APB1ENR_CAN1EN, RCC_APB1ENR_CAN1EN);
  EXPECT_EQ(stm32_fake_gpiob.AFR[1] & 0xFFu, 0x99u);           // PB8/PB9 = AF9
  EXPECT_EQ((stm32_fake_gpiob.MODER >> 16) & 0xFu, 0xAu);      // both alternate function
  EXPECT_EQ(can.MCR & (CAN_MCR_ABOM | CAN_MCR_TXFP | CAN_MCR_INRQ), CAN_MCR_ABOM | CAN_MCR_TXFP);
  EXPECT_EQ(can.BTR, bxcan_btr(BXCAN_1MBIT));
  EXPECT_EQ(can.FMR & CAN_FMR_FINIT, 0u);                      // filters active
  EXPECT_EQ(can.FA1R & 3u, 1u);                                // bank 0 only
  EXPECT_EQ(can.FM1R & 1u, 1u);                                // identifier list
  EXPECT_EQ(can.FS1R & 1u, 0u);                                // 16-bit scale
  EXPECT_EQ(can.FFA1R & 1u, 0u);                               // FIFO 0
  // 16-bit list entry: STID in bits 15:5, RTR = IDE = 0 (data frames, standard IDs).
  EXPECT_EQ(can.FB[0].FR1, (0x100u << 5) | ((0x100u << 5) << 16));
  EXPECT_EQ(can.FB[0].FR2, (0x100u << 5) | ((0x100u << 5) << 16));
  EXPECT_EQ(can.IER & (CAN_IER_FMPIE0 | CAN_IER_TMEIE | CAN_IER_BOFIE), CAN_IER_FMPIE0 | CAN_IER_TMEIE | CAN_IER_BOFIE);
}

TEST_F(Bxcan, FiveIdsUseTwoFilterBanks) {
  reset_regs();
  const uint32_t ids[] = {0x100, 0x101, 0x300, 0x301, 0x7FF};
  ASSERT_TRUE(can_init(BXCAN_500KBIT, ids, 5));
  EXPECT_EQ(can.FA1R & 3u, 3u);
  EXPECT_EQ(can.FB[0].FR1, (0x100u << 5) | (0x101u << 5) << 16);
  EXPECT_EQ(can.FB[0].FR2, (0x300u << 5) | (0x301u << 5) << 16);
  EXPECT_EQ(can.FB[1].FR1 & 0xFFFFu, 0x7FFu << 5);
  EXPECT_FALSE(can_init(BXCAN_1MBIT, ids, 0));
  EXPECT_FALSE(can_init(BXCAN_1MBIT, ids, BXCAN_MAX_RX_IDS + 1));
}

TEST_F(Bxcan, SendLoadsTheMailboxNamedByTsrCode) {
  can.TSR = CAN_TSR_TME_ALL | (2u << CAN_TSR_CODE_SHIFT);  // all empty, next = mailbox 2
  const seat_can_frame_t f = frame(SEAT_CAN_ID_DAMPER_CMD, 0x10);
  ASSERT_EQ(can_send(&f), 0);
  EXPECT_EQ(can.TX[2].TIR, (0x101u << 21) | CAN_TIR_TXRQ);
  EXPECT_EQ(can.TX[2].TDTR & 0xFu, 8u);
  EXPECT_EQ(can.TX[2].TDLR, 0x13121110u);
  EXPECT_EQ(can.TX[2].TDHR, 0x17161514u);
  EXPECT_EQ(can_stats()->tx_frames, 1u);
}

TEST_F(Bxcan, SendWritesOnlyTheDlcFieldOfTdtrClampedToEight) {
  // RM0090 §32.9.3 CAN_TDTxR: DLC in bits 3:0, TGT (time stamp in the frame) in bit 8, TIME in 31:16.
  // seat_can_frame_t.len is 0..8; a larger value must not spill into TGT or TIME.
  can.TSR = CAN_TSR_TME_ALL | (0u << CAN_TSR_CODE_SHIFT);
  seat_can_frame_t f = frame(SEAT_CAN_ID_DAMPER_CMD, 0);
  f.len = 3;
  ASSERT_EQ(can_send(&f), 0);
  EXPECT_EQ(can.TX[0].TDTR, 3u);
  f.len = 0x1F;  // written raw: DLC 15 and the reserved bit 4
  ASSERT_EQ(can_send(&f), 0);
  EXPECT_EQ(can.TX[0].TDTR, 8u);
}

TEST_F(Bxcan, QueueWhenMailboxesBusyRefillFromTxInterruptRefuseWhenFull) {
  can.TSR = 0;  // all three mailboxes busy
  for (uint8_t i = 0; i < 4; ++i) {
    const seat_can_frame_t f = frame(0x300, uint8_t(16 * i));
    ASSERT_EQ(can_send(&f), 0) << i;
  }
  const seat_can_frame_t extra = frame(0x301, 0);
  EXPECT_EQ(can_send(&extra), -1);
  EXPECT_EQ(can_stats()->tx_dropped, 1u);
  EXPECT_EQ(can_stats()->tx_frames, 0u);
  // Mailbox 1 completed with a transmit error: counted, its flags cleared by writing 1 (RQCP1).
  can.TSR = (CAN_TSR_RQCP0 << 8) | (CAN_TSR_TERR0 << 8);
  CAN1_TX_IRQHandler();
  EXPECT_EQ(can_stats()->tx_errors, 1u);
  EXPECT_EQ(can.TSR, CAN_TSR_RQCP0 << 8);
  EXPECT_EQ(can_stats()->tx_frames, 0u);  // the fake TSR shows no empty mailbox: nothing loaded
  // Mailbox 1 empty: the fake TSR keeps showing it empty, so the ISR drains the whole queue into it in
  // order - the last frame queued is the one left in the mailbox.
  can.TSR = (CAN_TSR_TME0 << 1) | (1u << CAN_TSR_CODE_SHIFT);
  CAN1_TX_IRQHandler();
  EXPECT_EQ(can_stats()->tx_frames, 4u);
  EXPECT_EQ(can.TX[1].TDLR & 0xFFu, 48u);
  // Queue empty again: a free mailbox is used directly.
  can.TSR = CAN_TSR_TME_ALL;
  EXPECT_EQ(can_send(&extra), 0);
  EXPECT_EQ(can.TX[0].TIR, (0x301u << 21) | CAN_TIR_TXRQ);
}

TEST_F(Bxcan, BusOffAbortsMailboxesFlushesQueueAndCounts) {
  can.TSR = 0;
  const seat_can_frame_t f = frame(0x101, 0);
  ASSERT_EQ(can_send(&f), 0);
  ASSERT_EQ(can_send(&f), 0);
  can.ESR = CAN_ESR_BOFF;
  CAN1_SCE_IRQHandler();
  EXPECT_EQ(can_stats()->bus_off_events, 1u);
  EXPECT_EQ(can_stats()->tx_dropped, 2u);
  EXPECT_EQ(can.TSR, CAN_TSR_ABRQ0 | (CAN_TSR_ABRQ0 << 8) | (CAN_TSR_ABRQ0 << 16));
  EXPECT_EQ(can.MSR, CAN_MSR_ERRI);
  EXPECT_EQ(can.MCR & CAN_MCR_ABOM, CAN_MCR_ABOM);  // the controller recovers by itself
  // Nothing stale is sent after recovery: the TX interrupt finds an empty queue.
  can.TSR = CAN_TSR_TME_ALL;
  CAN1_TX_IRQHandler();
  EXPECT_EQ(can_stats()->tx_frames, 0u);
  // A status-change interrupt without bus-off only clears the flag.
  can.ESR = 0;
  CAN1_SCE_IRQHandler();
  EXPECT_EQ(can_stats()->bus_off_events, 1u);
}

TEST_F(Bxcan, ReceiveCopiesDataFramesAndCountsOverruns) {
  seat_can_frame_t out;
  EXPECT_FALSE(can_poll_rx(&out));
  can.RX[0].RIR = 0x100u << 21;
  can.RX[0].RDTR = 8u;
  can.RX[0].RDLR = 0x04030201u;
  can.RX[0].RDHR = 0x08070605u;
  can.RF0R = 1u;  // one message pending
  CAN1_RX0_IRQHandler();
  EXPECT_EQ(can.RF0R, CAN_RF0R_RFOM0);  // released
  ASSERT_TRUE(can_poll_rx(&out));
  EXPECT_EQ(out.id, 0x100u);
  EXPECT_EQ(out.len, 8u);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(out.data[i], i + 1);
  EXPECT_FALSE(can_poll_rx(&out));

  can.RX[0].RDTR = 3u;  // short frame: bytes beyond len are 0
  can.RF0R = 1u;
  CAN1_RX0_IRQHandler();
  ASSERT_TRUE(can_poll_rx(&out));
  EXPECT_EQ(out.len, 3u);
  EXPECT_EQ(out.data[2], 3u);
  EXPECT_EQ(out.data[3], 0u);

  for (uint32_t dlc : {0u, 4u, 5u, 15u}) {  // DLC > 8 means 8 bytes (classic CAN)
    can.RX[0].RDTR = dlc;
    can.RF0R = 1u;
    CAN1_RX0_IRQHandler();
    ASSERT_TRUE(can_poll_rx(&out));
    const uint32_t len = dlc > 8u ? 8u : dlc;
    EXPECT_EQ(out.len, len);
    for (uint32_t i = 0; i < 8; ++i) EXPECT_EQ(out.data[i], i < len ? i + 1u : 0u) << "dlc " << dlc << " byte " << i;
  }

  can.RX[0].RIR = (0x100u << 21) | CAN_RIR_IDE;  // extended ID: dropped
  can.RF0R = 1u;
  CAN1_RX0_IRQHandler();
  EXPECT_FALSE(can_poll_rx(&out));

  can.RX[0].RIR = 0x100u << 21;
  for (int i = 0; i < 17; ++i) {  // ring of 16
    can.RF0R = 1u;
    CAN1_RX0_IRQHandler();
  }
  EXPECT_EQ(can_stats()->rx_overruns, 1u);
  can.RF0R = CAN_RF0R_FOVR0;  // hardware FIFO overrun
  CAN1_RX0_IRQHandler();
  EXPECT_EQ(can_stats()->rx_overruns, 2u);
  int n = 0;
  while (can_poll_rx(&out)) ++n;
  EXPECT_EQ(n, 16);
  EXPECT_EQ(can_stats()->rx_frames, 2u + 4u + 16u);
}
